#include "io/formats/volume_source.h"

#include "io/formats/vdb_loader.h"

namespace vpl {

std::vector<Volume> loadVolumes(const std::vector<VolumeSpec>& specs) {
    std::vector<Volume> out;
    for (const VolumeSpec& s : specs) {
        Volume v;
        if (s.kind == VolumeSpec::Kind::Box) {
            v = makeBoxVolume(s.boxMin, s.boxMax, s.boxDensity, s.worldFromVolume);
            v.sigmaS = s.sigmaS;
            v.sigmaA = s.sigmaA;
            v.g = s.g;
        } else {
            v = loadVdbVolume(s);
        }
        v.validate();  // the config reader and the loader have checked every rule: a throw here is a bug
        out.push_back(std::move(v));
    }
    return out;
}

}  // namespace vpl
