#include "vision/decoder.hpp"

#include <algorithm>
#include <limits>
#include <new>
#include <variant>

#include "vision/decode_plan.hpp"
#include "vision/opencv_error.hpp"
#include "vision/subpixel.hpp"

namespace procam::vision {

using detail::DecodePlan;
using detail::StatePlanes;

double DecodeResult::validFraction() const {
  if (mask.empty()) return 0.0;
  return static_cast<double>(cv::countNonZero(mask)) / static_cast<double>(mask.total());
}

namespace {

// Streaming state of one sample type. Captures that cannot be used yet (the first of a pair,
// a bit that waits for the references) are copied into a slot; everything else is consumed as it
// arrives, one pass over the capture.
template <class T>
class Stream {
 public:
  Stream(DecodePlan plan, cv::Size size) : plan_(std::move(plan)), size_(size) {
    const int type = cv::DataType<T>::type;
    const bool refs = plan_.hasReferences();
    if (refs) range_.create(size, type);
    if (plan_.need_sum) sum_.create(size, sizeof(T) == 1 ? CV_16U : CV_32S);
    margin_.create(size, type);
    for (const Axis axis : {Axis::kCols, Axis::kRows})
      for (int p = 0; p < plan_.codePlanes(axis); ++p)
        code_[static_cast<std::size_t>(axis)][static_cast<std::size_t>(p)].create(size, CV_8U);
    state_.range = refs ? range_.ptr<T>() : nullptr;
    state_.sum = plan_.need_sum ? reinterpret_cast<kernels::Wide<T>*>(sum_.data) : nullptr;
    state_.margin = margin_.ptr<T>();
    for (std::size_t a = 0; a < kAxisCount; ++a)
      for (std::size_t p = 0; p < 2; ++p)
        state_.code[a][p] = code_[a][p].empty() ? nullptr : code_[a][p].ptr<std::uint8_t>();
    // Slots: with sub-pixel refinement every capture is kept (the refinement reads them at the
    // end). Otherwise a complement pair shares one slot (only its first capture waits), and a
    // frame that waits for the references has its own.
    const std::size_t frames = plan_.frames.size();
    slot_of_.assign(frames, -1);
    int slots = 0;
    for (std::size_t i = 0; i < frames; ++i) {
      const FrameTag& f = plan_.frames[i];
      if (slot_of_[i] >= 0 || f.role == FrameRole::kSkip) continue;
      if (plan_.options.subpixel || f.role == FrameRole::kWhite || f.role == FrameRole::kBlack) {
        slot_of_[i] = slots++;
        continue;
      }
      const detail::BitSource& b = source(f);
      if (b.decision == BitDecision::kComplement) {
        slot_of_[static_cast<std::size_t>(b.pattern)] = slots;
        slot_of_[static_cast<std::size_t>(b.complement)] = slots++;
      } else {
        slot_of_[i] = slots++;
      }
    }
    slots_.resize(static_cast<std::size_t>(slots));
    for (auto& s : slots_) s.create(size, type);
    // Written once here, where a unit sets up, so that its first set does not fault their pages
    // in while it decodes on the frame's time (a fault is several microseconds on a VM: a
    // 640x480 set's first references cost 3 ms that way, later ones 0.1 ms).
    for (cv::Mat* m : {&range_, &sum_, &margin_}) m->setTo(0);
    for (auto& axis : code_)
      for (cv::Mat& m : axis) m.setTo(0);
    for (auto& s : slots_) s.setTo(0);
    have_.assign(frames, false);
    used_.assign(frames, false);
    scratch_.reserve(kChunk);
    reset();
  }

  void reset() {
    std::fill(have_.begin(), have_.end(), false);
    std::fill(used_.begin(), used_.end(), false);
    refs_ready_ = false;
    detail::clearState(state_, size_.area());
  }

  const DecodePlan& plan() const { return plan_; }
  bool complete() const {
    return std::all_of(have_.begin(), have_.end(), [](bool b) { return b; });
  }

  std::expected<void, std::string> add(std::size_t index, const cv::Mat& capture) {
    if (have_[index])
      return std::unexpected("decode: frame " + std::to_string(index) + " (" +
                             frameName(plan_.frames[index]) +
                             ") given twice in one set, expected each frame once");
    have_[index] = true;
    const FrameTag& f = plan_.frames[index];
    if (f.role == FrameRole::kSkip) return {};  // counted, never read
    // A complement the chosen decision does not use (threshold decisions) is only counted.
    if (f.role == FrameRole::kComplement && source(f).decision == BitDecision::kThreshold)
      return {};
    if (plan_.options.subpixel || !ready(index)) {
      capture.copyTo(slot(index));
      if (!ready(index)) return {};
    }
    if (f.role == FrameRole::kWhite || f.role == FrameRole::kBlack) {
      consumeReferences(index, capture);
      return {};
    }
    consumeBit(source(f), index, capture);
    return {};
  }

  std::expected<void, std::string> finish(DecodeResult& out) {
    std::string missing;
    for (std::size_t i = 0; i < have_.size(); ++i)
      if (!have_[i])
        missing += (missing.empty() ? "" : ", ") + std::to_string(i) + " (" +
                   frameName(plan_.frames[i]) + ")";
    if (!missing.empty())
      return std::unexpected("decode: set incomplete, frames missing: " + missing);
    detail::prepareResult(plan_, size_, out);
    const std::size_t n = size_.area();
    for (std::size_t off = 0; off < n; off += kChunk) {
      const std::size_t len = std::min(kChunk, n - off);
      detail::OutputRun run{out.col.empty() ? nullptr : out.col.ptr<float>() + off,
                            out.row.empty() ? nullptr : out.row.ptr<float>() + off,
                            out.mask.ptr<std::uint8_t>() + off, out.confidence.ptr<float>() + off};
      detail::finishRun(plan_, detail::offsetBy(state_, off), run, scratch_, len);
    }
    if (plan_.options.subpixel) {
      SubpixelFrames frames;
      for (std::size_t i = 0; i < plan_.frames.size(); ++i) {
        const FrameTag& f = plan_.frames[i];
        const auto a = static_cast<std::size_t>(f.axis);
        const auto b = static_cast<std::size_t>(f.bit);
        switch (f.role) {
          case FrameRole::kWhite:
            frames.white = slot(i);
            break;
          case FrameRole::kBlack:
            frames.black = slot(i);
            break;
          case FrameRole::kSkip:
            break;
          case FrameRole::kPattern:
            frames.pattern[a][b] = slot(i);
            break;
          case FrameRole::kComplement:
            if (source(f).decision != BitDecision::kThreshold) frames.complement[a][b] = slot(i);
            break;
        }
      }
      if (auto ok = refineSubpixel(plan_.spec, frames, out, plan_.options.subpixel_radius); !ok)
        return ok;
    }
    reset();
    return {};
  }

 private:
  static constexpr std::size_t kChunk = 8192;

  const detail::BitSource& source(const FrameTag& f) const {
    return plan_.bits[static_cast<std::size_t>(f.axis)][static_cast<std::size_t>(f.bit)];
  }
  cv::Mat& slot(std::size_t index) { return slots_[static_cast<std::size_t>(slot_of_[index])]; }

  // Whether a frame can be consumed now (all the others it is combined with are here).
  bool ready(std::size_t index) const {
    const FrameTag& f = plan_.frames[index];
    if (f.role == FrameRole::kWhite || f.role == FrameRole::kBlack)
      return have_[static_cast<std::size_t>(plan_.white)] &&
             have_[static_cast<std::size_t>(plan_.black)];
    const detail::BitSource& b = source(f);
    const bool pair = b.complement < 0 || b.decision == BitDecision::kThreshold ||
                      (have_[static_cast<std::size_t>(b.pattern)] &&
                       have_[static_cast<std::size_t>(b.complement)]);
    const bool refs = b.decision == BitDecision::kComplement || refs_ready_;
    return pair && refs && (f.role == FrameRole::kPattern || b.decision != BitDecision::kThreshold);
  }

  // The frame's pixels: the capture that just arrived, or its stored copy.
  const cv::Mat& pixels(int index, std::size_t arriving, const cv::Mat& capture) {
    const auto i = static_cast<std::size_t>(index);
    return i == arriving && !plan_.options.subpixel ? capture : slot(i);
  }

  void consumeReferences(std::size_t arriving, const cv::Mat& capture) {
    const cv::Mat& w = pixels(plan_.white, arriving, capture);
    const cv::Mat& b = pixels(plan_.black, arriving, capture);
    const auto width = static_cast<std::size_t>(size_.width);
    for (int y = 0; y < size_.height; ++y)
      detail::applyReferences(detail::offsetBy(state_, static_cast<std::size_t>(y) * width),
                              w.ptr<T>(y), b.ptr<T>(y), width);
    used_[static_cast<std::size_t>(plan_.white)] = used_[static_cast<std::size_t>(plan_.black)] =
        true;
    refs_ready_ = true;
    // Bits that waited for the references.
    for (std::size_t i = 0; i < plan_.frames.size(); ++i) {
      const FrameTag& f = plan_.frames[i];
      if (f.role != FrameRole::kPattern || !have_[i] || used_[i]) continue;
      if (ready(i)) consumeBit(source(f), i, slot(i));
    }
  }

  void consumeBit(const detail::BitSource& b, std::size_t arriving, const cv::Mat& capture) {
    const cv::Mat& p = pixels(b.pattern, arriving, capture);
    const bool pair = b.decision != BitDecision::kThreshold;
    const cv::Mat* c = pair ? &pixels(b.complement, arriving, capture) : nullptr;
    const FrameTag& f = plan_.frames[static_cast<std::size_t>(b.pattern)];
    const auto width = static_cast<std::size_t>(size_.width);
    for (int y = 0; y < size_.height; ++y)
      detail::applyBit(plan_, detail::offsetBy(state_, static_cast<std::size_t>(y) * width), f.axis,
                       f.bit, p.ptr<T>(y), c ? c->ptr<T>(y) : nullptr, width);
    used_[static_cast<std::size_t>(b.pattern)] = true;
    if (b.complement >= 0) used_[static_cast<std::size_t>(b.complement)] = true;
  }

  DecodePlan plan_;
  cv::Size size_;
  cv::Mat range_, sum_, margin_;
  std::array<std::array<cv::Mat, 2>, kAxisCount> code_;
  StatePlanes<T> state_;
  std::vector<int> slot_of_;
  std::vector<cv::Mat> slots_;
  std::vector<bool> have_, used_;
  bool refs_ready_ = false;
  detail::FinishScratch scratch_;
};

}  // namespace

struct StreamingDecoder::Impl {
  std::variant<Stream<std::uint8_t>, Stream<std::uint16_t>> stream;
  cv::Size size;
  int depth;
};

StreamingDecoder::StreamingDecoder(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
StreamingDecoder::StreamingDecoder(StreamingDecoder&&) noexcept = default;
StreamingDecoder& StreamingDecoder::operator=(StreamingDecoder&&) noexcept = default;
StreamingDecoder::~StreamingDecoder() = default;

std::expected<StreamingDecoder, std::string> StreamingDecoder::create(
    const CodeSpec& spec, std::vector<FrameTag> frames, cv::Size size, int depth,
    const DecodeOptions& options) {
  if (size.width < 1 || size.height < 1)
    return std::unexpected("decode: capture size " + std::to_string(size.width) + "x" +
                           std::to_string(size.height) + ", expected a positive size");
  if (depth != CV_8U && depth != CV_16U)
    return std::unexpected("decode: capture depth " + std::to_string(depth) +
                           ", expected CV_8U or CV_16U");
  auto plan = DecodePlan::make(spec, std::move(frames), options);
  if (!plan) return std::unexpected(plan.error());
  try {
    std::unique_ptr<Impl> impl;
    if (depth == CV_8U) {
      impl.reset(new Impl{std::variant<Stream<std::uint8_t>, Stream<std::uint16_t>>(
                              std::in_place_index<0>, std::move(*plan), size),
                          size, depth});
    } else {
      impl.reset(new Impl{std::variant<Stream<std::uint8_t>, Stream<std::uint16_t>>(
                              std::in_place_index<1>, std::move(*plan), size),
                          size, depth});
    }
    return StreamingDecoder(std::move(impl));
  } catch (const cv::Exception& e) {
    return std::unexpected("decode: cannot allocate the decoder state (" + openCvRefusal(e) + ")");
  } catch (const std::bad_alloc&) {
    return std::unexpected("decode: cannot allocate the decoder state, out of memory");
  }
}

std::expected<void, std::string> StreamingDecoder::add(std::size_t index, const cv::Mat& capture) {
  const auto& frames = this->frames();
  if (index >= frames.size())
    return std::unexpected("decode: frame index " + std::to_string(index) + ", expected 0 to " +
                           std::to_string(frames.size() - 1));
  if (capture.size() != impl_->size || capture.channels() != 1 || capture.depth() != impl_->depth)
    return std::unexpected(
        "decode: frame " + std::to_string(index) + " (" + frameName(frames[index]) + ") is " +
        std::to_string(capture.cols) + "x" + std::to_string(capture.rows) + " with " +
        std::to_string(capture.channels()) + " channel(s) of depth " +
        std::to_string(capture.depth()) + ", expected " + std::to_string(impl_->size.width) + "x" +
        std::to_string(impl_->size.height) + ", 1 channel, depth " + std::to_string(impl_->depth));
  try {
    return std::visit([&](auto& s) { return s.add(index, capture); }, impl_->stream);
  } catch (const cv::Exception& e) {
    return std::unexpected("decode: frame " + std::to_string(index) + ": " + openCvRefusal(e));
  }
}

std::expected<void, std::string> StreamingDecoder::add(const FrameTag& tag,
                                                       const cv::Mat& capture) {
  const auto& frames = this->frames();
  const auto it = std::find(frames.begin(), frames.end(), tag);
  if (it == frames.end())
    return std::unexpected("decode: no frame " + frameName(tag) +
                           " in the layout, expected one of its frames");
  return add(static_cast<std::size_t>(it - frames.begin()), capture);
}

bool StreamingDecoder::complete() const {
  return std::visit([](const auto& s) { return s.complete(); }, impl_->stream);
}

std::expected<void, std::string> StreamingDecoder::finish(DecodeResult& out) {
  try {
    return std::visit([&](auto& s) { return s.finish(out); }, impl_->stream);
  } catch (const cv::Exception& e) {
    return std::unexpected("decode: " + openCvRefusal(e));
  }
}

void StreamingDecoder::reset() {
  std::visit([](auto& s) { s.reset(); }, impl_->stream);
}

const std::vector<FrameTag>& StreamingDecoder::frames() const {
  return std::visit([](const auto& s) -> const std::vector<FrameTag>& { return s.plan().frames; },
                    impl_->stream);
}

}  // namespace procam::vision
