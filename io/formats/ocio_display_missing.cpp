// OpenColorIO display transforms in a build without OpenColorIO: every use is
// refused, naming what to install (rendering needs no OpenColorIO).
#include "io/formats/ocio_display.h"

#include "pipeline/error.h"

namespace vpl {

bool haveOpenColorIo() { return false; }

struct OcioDisplay::Impl {};

OcioDisplay::OcioDisplay(const OcioSettings& s) {
    throw InputError(s.configWhere, "this vplpool was built without OpenColorIO, which --ocio needs (Debian: "
                                    "apt-get install libopencolorio-dev, then rebuild; `./vplpool test` installs it)");
}

OcioDisplay::~OcioDisplay() = default;

std::vector<std::uint8_t> OcioDisplay::displayRgba8(const std::vector<float>&, float) const { return {}; }

const std::string& OcioDisplay::fingerprint() const {
    static const std::string none;
    return none;
}

}  // namespace vpl
