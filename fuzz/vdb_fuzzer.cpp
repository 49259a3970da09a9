// libFuzzer target: any bytes as a .vdb file through the OpenVDB volume reader
// (io/formats/vdb_loader.cpp), grid "density". The reader takes a path, so each input
// is written over one temporary file first. Bad input must be an InputError,
// and a volume that loads must pass Volume::validate; anything else (a crash,
// a sanitizer report, another exception) is a finding.
#include "io/formats/vdb_loader.h"
#include "pipeline/error.h"

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace {

std::string scratchFile;

void removeScratchFile() { std::remove(scratchFile.c_str()); }

// One file in $TMPDIR per process, removed at exit.
const std::string& scratchPath() {
    if (scratchFile.empty()) {
        const char* tmp = std::getenv("TMPDIR");
        std::string name = std::string(tmp && *tmp ? tmp : "/tmp") + "/vplpool-vdb-fuzz.XXXXXX";
        const int fd = ::mkstemp(name.data());
        if (fd < 0) {
            std::perror("vdb_fuzzer: mkstemp");
            std::abort();
        }
        ::close(fd);
        scratchFile = name;
        std::atexit(removeScratchFile);
    }
    return scratchFile;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string& path = scratchPath();
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f || std::fwrite(data, 1, size, f) != size || std::fclose(f) != 0) {
        std::perror("vdb_fuzzer: writing the input");
        std::abort();
    }
    vpl::VolumeSpec spec;
    spec.kind = vpl::VolumeSpec::Kind::Vdb;
    spec.file = path;
    spec.grid = "density";
    spec.fileWhere = spec.gridWhere = vpl::SourceLoc{"fuzz.yaml", 2, 11, {}};
    try {
        vpl::loadVdbVolume(spec).validate();
    } catch (const vpl::InputError&) {
    }
    return 0;
}
