// Frame addressing for farms (issue 10, item 1): `--frame-range A-B[xSTEP]`,
// the convention of Houdini's `hrender -f` and Blender's -s/-e/-j. Frames count
// from 1, like the frame.NNNN file names.
#pragma once

#include <string_view>

namespace dragonfire::cli {

// The scene reader's limit on `frames` (docs/scene-format.md).
inline constexpr int kMaxFrame = 100000;

struct FrameRange {
    int first = 1;
    int last = 1;
    int step = 1;

    // Whether frame f is written: first, first + step, ... up to last.
    bool contains(int f) const { return f >= first && f <= last && (f - first) % step == 0; }
    // How many frames are written.
    int count() const { return (last - first) / step + 1; }
};

// "A", "A-B" or "A-BxSTEP" with 1 <= A <= B <= max_frame and STEP >= 1, all
// decimal. Throws InvalidInput naming --frame-range and the expected form.
FrameRange parse_frame_range(std::string_view text, int max_frame = kMaxFrame);

}  // namespace dragonfire::cli
