#pragma once
// The progress of a long job's stages ("procamd: [scan] wall_north"), through the default
// logger (log.hpp). On a terminal it is a display, not a log: one line that rewrites itself,
// cleared by any message written meanwhile and drawn again by the next update; hidden when the
// level is above info. Elsewhere (a pipe, the journal) each update is a log line without escape
// codes: info for the first update of a stage and then at most once a minute (a journal shows
// where a long run is without a line a frame), debug for the rest.
#include <cstdint>
#include <string_view>

namespace procam::logging {

// `stage` "" leaves the "[stage] " label out.
void progress(std::string_view stage, std::string_view text);
// A count through a stage: "[run] frame 120 of 600 (20 %), 8.1 s, about 32 s left" (the
// estimate from the pace so far). On a terminal the progress line; elsewhere an info line each
// time the count passes a tenth of the total (and the first), debug otherwise.
void progressCount(std::string_view stage, std::string_view what, std::int64_t done,
                   std::int64_t total, double elapsed_s);
// Whether updates are drawn as the terminal's progress line: for progress that is only worth
// showing there (the timing mode's frame count of a run of seconds).
bool progressDrawn();
// The progress line, if one is shown, stays on a line of its own (the job's end).
void endProgress();

}  // namespace procam::logging
