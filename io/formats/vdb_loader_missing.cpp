// The .vdb reader in a build without OpenVDB: every .vdb volume is refused,
// naming what to install (the render tier can do without OpenVDB).
#include "io/formats/vdb_loader.h"

#include "pipeline/error.h"

namespace vpl {

bool haveOpenVdb() { return false; }

Volume loadVdbVolume(const VolumeSpec& spec) {
    throw InputError(spec.fileWhere, "volume " + spec.file +
                                         ": this vplpool was built without OpenVDB, which reading .vdb files needs "
                                         "(Debian: apt-get install libopenvdb-dev libboost-iostreams-dev zlib1g-dev, then "
                                         "rebuild); generated box volumes work without it");
}

}  // namespace vpl
