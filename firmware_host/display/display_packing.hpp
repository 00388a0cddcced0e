#pragma once
// The display side's one frame format and its CPU half. Every packed frame the display pipeline
// hands out is the renderer's: CV_8UC4 R, G, B, A bytes of the 24-bit video pixel, slot k at
// render::planeLocation(k) (render/plane_order.hpp, the DLPC350 order). The simulated projectors
// read it through rendererPlaneWord (a hw::sim::PlaneWordFn), so what the light transport shows
// is exactly what a real controller would receive over its video port.
//
// packDriveImage() is the renderer's bit-plane packer run on the CPU, for frames that do not come
// from the GPU (test patterns, the uncorrected baseline): the same quantiser
// (render::quantizeLevel, shared with the shader), the same thermometer code and the same pattern
// planes, so a CPU-packed frame of the GPU's drive image equals the GPU's packed frame bit for
// bit (tests/firmware_host/display_test.cpp checks it).
#include <cstdint>
#include <expected>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "sched/slot_plan.hpp"

namespace procam::unit {

// Slot word (bit k = slot k) of pixel (x, y) of a renderer-packed CV_8UC4 (or CV_8UC3) frame.
// Signature of hw::sim::PlaneWordFn.
std::uint32_t rendererPlaneWord(const cv::Mat& frame, int x, int y);

// The whole frame as slot words (CV_32SC1), e.g. for hw::sim::packedWord32 consumers.
cv::Mat rendererFrameWords(const cv::Mat& frame);

// Packs `drive` (CV_8UC3 BGR drive levels, linear light as the composite writes them) for the
// slots of one projector's frame plan, frame number `frame` (the dither phase), with `codes`
// (CV_32SC1 code words, bit p = pattern p, of the drive's size; empty: all zero).
// Returns CV_8UC4 in the renderer's byte order (alpha 255, as the GPU writes it).
std::expected<cv::Mat, std::string> packDriveImage(const cv::Mat& drive,
                                                   const std::vector<sched::Slot>& slots,
                                                   std::int64_t frame, const cv::Mat& codes);

// The kernel packDriveWords runs for a frame of one LED group (the plans' usual case): kAuto
// takes the AVX2 one where the CPU has AVX2 and FMA and the frame's levels have its exact float
// form (they do for render::quantizeLevel), else the portable table look-ups; kPortable pins the
// latter and kAvx2 the former (an error where it cannot run), for the tests and the benchmark.
// Every kernel gives the same words.
enum class PackKernel { kAuto, kPortable, kAvx2 };
bool packAvx2Available();  // this CPU runs the AVX2 kernel

// The same packing straight into slot words (CV_32SC1, bit k = slot k): equal to
// rendererFrameWords(packDriveImage(drive, slots, frame, codes)) bit for bit, without the byte
// format in between. The frame source of the run stage packs every frame this way (the code
// planes change every frame, the picture need not), so it is made cheap: per frame a table of
// levels per dither cell and drive sum (filled by render::quantizeLevel itself, so the arithmetic
// stays the shared one) and one word per lit-plane count, then per pixel a few look-ups, or 8
// pixels a step with AVX2 (PackKernel).
std::expected<cv::Mat, std::string> packDriveWords(const cv::Mat& drive,
                                                   const std::vector<sched::Slot>& slots,
                                                   std::int64_t frame, const cv::Mat& codes,
                                                   PackKernel kernel = PackKernel::kAuto);
// The same into `out`, reallocated only when it is not already the drive's size in CV_32SC1
// (the run stage reuses its buffers: a fresh 800x600 frame is first touched page by page).
std::expected<void, std::string> packDriveWordsInto(const cv::Mat& drive,
                                                    const std::vector<sched::Slot>& slots,
                                                    std::int64_t frame, const cv::Mat& codes,
                                                    cv::Mat& out,
                                                    PackKernel kernel = PackKernel::kAuto);

}  // namespace procam::unit
