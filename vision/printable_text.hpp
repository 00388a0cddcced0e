#pragma once
// Text from a file or a peer, made safe to show on a terminal. A unit file's value with an escape
// sequence in it was echoed raw in the error message and drove the user's terminal (colours,
// titles, cursor moves; some terminals answer queries into their input). Control characters
// other than newline and tab, DEL, the C1 controls (U+0080-U+009F, which some terminals take as
// ESC [) and bytes that are not UTF-8 are shown as \xNN; other UTF-8 text is kept as written.
#include <string>
#include <string_view>

namespace procam::vision {

std::string printable(std::string_view text);

}  // namespace procam::vision
