#pragma once
// The output folders of a batch of runs: their rules and their locks.
#include "io/sys/folder_rules.h"
#include "pipeline/config.h"

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace vpl {

// The PID of the vplpool process holding `folder`'s lock (as text, "unknown"
// when the lock file holds none), or nullopt when none does.
std::optional<std::string> folderLockHolder(const std::string& folder);

// The output folders of a batch. open() readies one config's folder right
// before its first file is written (a config that failed earlier wrote
// nothing and holds no folder), and refuses with an InputError at what chose
// the folder (the config's output.folder, --out, --scene, or the file), the
// batch going on with the next config:
// - a folder an earlier config of the batch writes into, since this config
//   would overwrite that one's frames;
// - a folder that holds a file the scene reads (`sceneFiles`: the glTF, its
//   buffers and images), which the run's outputs could overwrite, or that is,
//   contains or lies inside a folder of `apart` (io/sys/folder_rules.h);
// - a folder another vplpool process is writing into: each folder is locked
//   (flock on its .vplpool.lock, which holds the writer's PID) until this
//   OutputFolders ends, so a second render or reference into it is refused.
// Then the folder is made and checked writable (RuntimeFailure otherwise);
// temporary files of this program's outputs (isOwnOutputName) that a killed
// run left are removed; frame files of an earlier run that this one will not overwrite are
// named in a warning: they stay, but run.json and the statistics describe this run.
class OutputFolders {
public:
    OutputFolders() = default;
    ~OutputFolders();  // releases the locks
    OutputFolders(const OutputFolders&) = delete;
    OutputFolders& operator=(const OutputFolders&) = delete;

    // `apart`: folders this config's output folder must keep apart from (io/sys/folder_rules.h rule 2),
    // such as the goldens of --check-against.
    void open(const Config& cfg, const std::string& configPath, const std::vector<std::string>& sceneFiles,
              const std::vector<FolderUse>& apart = {});
    // open()'s refusals without its effects (nothing is made or locked), for a
    // command to call before it spends time on a probe or on metering.
    void check(const Config& cfg, const std::vector<std::string>& sceneFiles,
               const std::vector<FolderUse>& apart = {}) const;

private:
    std::map<std::string, std::string> owners_;  // folder (canonical) -> the config that writes there
    std::vector<int> locks_;                     // open descriptors of the folders' lock files
};

}  // namespace vpl
