#include "sched/trigger_sink.hpp"

namespace procam::sched {

std::string_view reasonName(InvalidReason reason) {
  switch (reason) {
    case InvalidReason::None:
      return "none";
    case InvalidReason::LateTrigger:
      return "late trigger";
    case InvalidReason::FrameSkipped:
      return "frame skipped";
  }
  return "?";
}

}  // namespace procam::sched
