#include "cli/frame_range.h"

#include "cli/diagnostics.h"
#include "cli/exit_status.h"

#include <string>

namespace dragonfire::cli {
namespace {

constexpr std::string_view kOption = "--frame-range";

[[noreturn]] void refuse(std::string_view text, const std::string& why)
{
    const std::string shown = text.empty() ? std::string("an empty value") : echo_argument(text);
    throw InvalidInput(std::string(kOption) + ": " + shown + " " + why +
                       " (expected A-B[xSTEP] with 1 <= A <= B, e.g. 1-48, 10-40x2 or 7)");
}

// One decimal number of the range, or the whole range refused.
int number(std::string_view text, std::string_view part, int high)
{
    if (part.empty() || part.find_first_not_of("0123456789") != part.npos) refuse(text, "is not a frame range");
    try {
        return static_cast<int>(parse_decimal(kOption, part, 1, high, "a frame from 1"));
    } catch (const InvalidInput&) {
        refuse(text, "has a number out of range (frames are 1 to " + std::to_string(high) + ")");
    }
}

}  // namespace

FrameRange parse_frame_range(std::string_view text, int max_frame)
{
    const std::size_t x = text.find('x');
    const std::string_view span = text.substr(0, x);
    const std::size_t dash = span.find('-');
    FrameRange range;
    range.first = number(text, span.substr(0, dash), max_frame);
    range.last = dash == span.npos ? range.first : number(text, span.substr(dash + 1), max_frame);
    range.step = x == text.npos ? 1 : number(text, text.substr(x + 1), max_frame);
    if (range.last < range.first) refuse(text, "ends before it starts");
    return range;
}

}  // namespace dragonfire::cli
