// The entry of the image codec module (dragonfire_image_codec.so), which the
// dragonfire command loads on its first image: OpenImageIO's implementation,
// for a command of the same version only (the types cross the boundary as
// they are).
#include "core/io/image_codec.h"

#include <cstring>

extern "C" __attribute__((visibility("default"))) const dragonfire::core::ImageCodec*
dragonfire_image_codec_v1(const char* version)
{
    if (version == nullptr || std::strcmp(version, DRAGONFIRE_VERSION) != 0) return nullptr;
    return &dragonfire::core::oiio_image_codec();
}
