#include "core/model/profile.h"

#include <algorithm>
#include <cmath>

namespace dragonfire::core {

const std::vector<float>& emitter_profile(const Scene& scene, std::size_t emitter)
{
    const auto& own = scene.emitters[emitter].profile;
    return own ? *own : scene.fire.profile;
}

std::vector<float> concatenated_profiles(const Scene& scene)
{
    std::vector<float> all(scene.fire.profile.begin(), scene.fire.profile.end());
    for (const EmitterSettings& e : scene.emitters) {
        if (e.profile) all.insert(all.end(), e.profile->begin(), e.profile->end());
    }
    return all;
}

std::size_t emitter_profile_offset(const Scene& scene, std::size_t emitter)
{
    if (!scene.emitters[emitter].profile) return 0;
    std::size_t offset = scene.fire.profile.size();
    for (std::size_t e = 0; e < emitter; ++e) {
        if (scene.emitters[e].profile) offset += scene.emitters[e].profile->size();
    }
    return offset;
}

namespace {

float lit_value(float v) { return std::isfinite(v) ? v : 0.0f; }

// Half the span of the lit pixels of one row, in pixels; 0 when none is lit.
float row_radius(std::span<const float> row, float threshold)
{
    std::size_t first = row.size(), last = 0;
    for (std::size_t x = 0; x < row.size(); ++x) {
        if (lit_value(row[x]) > threshold) {
            first = std::min(first, x);
            last = x;
        }
    }
    return first < row.size() ? 0.5f * static_cast<float>(last - first + 1) : 0.0f;
}

// Linear interpolation of `values` at `count` evenly spaced points over their whole length.
std::vector<float> resample(const std::vector<float>& values, std::size_t count)
{
    std::vector<float> out(count);
    const double span = static_cast<double>(values.size() - 1);
    for (std::size_t i = 0; i < count; ++i) {
        const double at = span * static_cast<double>(i) / static_cast<double>(count - 1);
        const std::size_t lo = std::min(static_cast<std::size_t>(at), values.size() - 1);
        const std::size_t hi = std::min(lo + 1, values.size() - 1);
        const double w = at - static_cast<double>(lo);
        out[i] = static_cast<float>((1.0 - w) * values[lo] + w * values[hi]);
    }
    return out;
}

}  // namespace

std::vector<float> profile_from_rows(std::span<const float> luminance, std::size_t width, std::size_t samples)
{
    if (width == 0 || samples < 2 || luminance.empty() || luminance.size() % width != 0) return {};
    float brightest = 0.0f;
    for (float v : luminance) brightest = std::max(brightest, lit_value(v));
    if (!(brightest > 0.0f)) return {};
    const float threshold = 0.5f * brightest;
    // Radii bottom row first: images store the top row first.
    const std::size_t rows = luminance.size() / width;
    std::vector<float> radii;
    radii.reserve(rows);
    for (std::size_t r = rows; r-- > 0;) radii.push_back(row_radius(luminance.subspan(r * width, width), threshold));
    // Drop the unlit margins below the base and above the tip.
    const auto base = std::find_if(radii.begin(), radii.end(), [](float v) { return v > 0.0f; });
    const auto tip = std::find_if(radii.rbegin(), radii.rend(), [](float v) { return v > 0.0f; }).base();
    std::vector<float> flame(base, tip);
    std::vector<float> profile = resample(flame, samples);
    const float widest = *std::max_element(flame.begin(), flame.end());
    // Values stay within [0, 1]: the division cannot exceed 1 as no sample exceeds the widest row.
    for (float& v : profile) v = std::min(v / widest, 1.0f);
    return profile;
}

}  // namespace dragonfire::core
