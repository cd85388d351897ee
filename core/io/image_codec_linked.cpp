// The library's codec: OpenImageIO linked in. (The dragonfire command defines
// image_codec() itself, so this file and OpenImageIO stay out of it.)
#include "core/io/image_codec.h"

namespace dragonfire::core {

const ImageCodec& image_codec() { return oiio_image_codec(); }

}  // namespace dragonfire::core
