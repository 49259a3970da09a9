#pragma once
// An OpenColorIO display/view transform in place of the tone map, for
// colour-managed pipelines (render.ocio / --ocio CONFIG --display D --view V):
// the frame's scene-linear radiance x 2^EV is taken as the config's
// `scene_linear` role (the renderer works in linear sRGB / Rec. 709
// primaries, so the config's scene_linear should be that) and transformed to
// the display and view, then clamped to [0, 1] and rounded to 8 bits. The
// EXRs stay scene-linear, untouched. Built with OpenColorIO where the build
// has it (haveOpenColorIo()); otherwise every use is refused, naming the package.
#include "pipeline/config.h"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace vpl {

bool haveOpenColorIo();

class OcioDisplay {
public:
    // Reads the config and builds the processor. The config and every LUT file
    // it names are read only as regular files (io/sys/regular_file.h: a FIFO is
    // refused, not waited on) and hashed. Throws InputError naming the config
    // file (what it is instead of a regular file; OpenColorIO's own message:
    // bad YAML, an unknown colour space, no scene_linear role, a LUT it cannot
    // parse, with any fragment of a LUT's bytes cut out) or the display / view
    // that the config lacks, listing the ones it has.
    explicit OcioDisplay(const OcioSettings& settings);
    ~OcioDisplay();
    OcioDisplay(const OcioDisplay&) = delete;
    OcioDisplay& operator=(const OcioDisplay&) = delete;

    // Linear RGB (3 floats per pixel) -> RGBA8 (alpha 255); non-finite values become 0.
    std::vector<std::uint8_t> displayRgba8(const std::vector<float>& linearRgb, float exposureEv) const;

    // A hash of the config's bytes and of every LUT file it names (path and
    // bytes): what --resume and farm merge compare, since the same path may
    // hold another look tomorrow.
    const std::string& fingerprint() const;

    struct Impl;

private:
    std::unique_ptr<Impl> impl_;
};

}  // namespace vpl
