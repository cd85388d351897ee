// libFuzzer target for scene reading and validation (parse_scene_text). Beyond
// the sanitizers' checks it enforces the reader's contract: a scene comes back
// exactly when there is no problem; every problem says what was expected and
// is one printable line of valid UTF-8 (the CLI prints them one per line to a
// terminal), bounded in length, so no input can forge output lines or garble
// a terminal.
#include "core/scene/scene_parse.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

namespace {

// Length of the UTF-8 sequence starting at s[i], or 0 when it is invalid
// (overlong forms, surrogates and code points past U+10FFFF included).
std::size_t utf8_sequence(std::string_view s, std::size_t i)
{
    const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
    const unsigned char b = byte(i);
    if (b < 0x80) return 1;
    std::size_t n = 0;
    unsigned char lo = 0x80, hi = 0xBF;
    if (b >= 0xC2 && b <= 0xDF) n = 2;
    else if (b >= 0xE0 && b <= 0xEF) {
        n = 3;
        if (b == 0xE0) lo = 0xA0;
        if (b == 0xED) hi = 0x9F;
    } else if (b >= 0xF0 && b <= 0xF4) {
        n = 4;
        if (b == 0xF0) lo = 0x90;
        if (b == 0xF4) hi = 0x8F;
    } else {
        return 0;
    }
    if (i + n > s.size()) return 0;
    if (byte(i + 1) < lo || byte(i + 1) > hi) return 0;
    for (std::size_t k = 2; k < n; ++k)
        if ((byte(i + k) & 0xC0) != 0x80) return 0;
    return n;
}

// Why `line` cannot be printed as one terminal line, or nullptr when it can.
const char* unprintable(std::string_view line)
{
    constexpr std::size_t kMaxLine = 4096;  // echoes of input are capped far below this
    if (line.empty()) return "empty problem line";
    if (line.size() > kMaxLine) return "problem line longer than 4096 bytes";
    for (std::size_t i = 0; i < line.size();) {
        const auto b = static_cast<unsigned char>(line[i]);
        if (b < 0x20 || b == 0x7F) return "control character in a problem line";
        const std::size_t n = utf8_sequence(line, i);
        if (n == 0) return "invalid UTF-8 in a problem line";
        i += n;
    }
    return nullptr;
}

[[noreturn]] void fail(const char* what, std::string_view line)
{
    std::fprintf(stderr, "fuzz_scene: %s: %.*s\n", what, static_cast<int>(std::min<std::size_t>(line.size(), 300)),
                 line.data());
    std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    const dragonfire::core::SceneParseResult result = dragonfire::core::parse_scene_text(text);
    if (result.scene.has_value() == !result.problems.empty())
        fail("a scene must come back exactly when there is no problem", "");
    for (const dragonfire::core::SceneProblem& problem : result.problems) {
        const std::string line = problem.line();
        if (const char* why = unprintable(line)) fail(why, line);
        // core/scene/scene_parse.h: every message ends with "(expected ...)".
        if (problem.message.find("(expected ") == std::string::npos || !problem.message.ends_with(')'))
            fail("a problem does not say what was expected", line);
    }
    // A valid scene must also survive what simulate does first with it.
    if (result.scene) (void)dragonfire::core::estimate_frame_bytes(*result.scene);
    return 0;
}
