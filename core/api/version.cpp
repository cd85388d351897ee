#include "dragonfire/version.h"

namespace dragonfire {

const char* version() noexcept { return DRAGONFIRE_VERSION_STRING; }

}  // namespace dragonfire
