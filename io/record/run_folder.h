#pragma once
// A frame sequence's output folder as a run leaves it, shared by the commands
// that write one: frame files, stats.csv and stats.jsonl (one row per finished
// frame, appended as each frame finishes), run.json (what ran, how, and how it
// ended). --resume reads them back to continue where a run stopped.
#include "io/sys/append_file.h"
#include "pipeline/config.h"
#include "pipeline/stats.h"

#include <memory>
#include <string>
#include <vector>

namespace vpl {

// Rewrites folder/stats.csv and folder/stats.jsonl, each atomically, with every row.
// Throws RuntimeFailure (writeFileAtomic) when they cannot be written.
void writeStatsFiles(const std::string& folder, const std::vector<std::string>& passNames,
                     const std::vector<FrameStats>& rows);

// The statistics files of a run as it goes: written whole with the rows it
// starts from (writeStatsFiles), then one row appended to each per finished
// frame, stats.csv first and stats.jsonl last (its row marks the frame as
// complete), each flushed to disk before append() returns. So a frame costs
// the same however many came before it, and a run stopped at any point leaves
// both files listing its finished frames; only a process killed during an
// append can leave a last line cut short, which readStatsJsonl drops.
class StatsFiles {
public:
    // Throws RuntimeFailure naming the file that cannot be written.
    StatsFiles(const std::string& folder, const std::vector<std::string>& passNames,
               const std::vector<FrameStats>& rows);
    // Throws RuntimeFailure naming the file; both files then end where they did
    // before the call (the frame is not listed in either).
    void append(const FrameStats& row);

private:
    std::unique_ptr<AppendFile> csv_, jsonl_;
};

// The most a run.json this program writes holds (the resolved config, the effect
// plan, versions): a larger file is not one of its run reports and is not read.
inline constexpr std::uint64_t kMaxRunJsonBytes = std::uint64_t(64) << 20;
// The most one stats.jsonl row takes (a row is some 700 bytes with every pass's column).
inline constexpr std::uint64_t kMaxStatsRowBytes = 4096;

// Reads a run.json back: its text, when it is a regular file of at most
// kMaxRunJsonBytes; InputError naming it otherwise (not a regular file, too
// large); RuntimeFailure when it cannot be read.
std::string readRunJsonText(const std::string& path);

// Reads a stats.jsonl back, of at most `maxRows` rows (its size is checked
// against maxRows x kMaxStatsRowBytes before it is read). Each line must be one statsJsonLine would write
// for the row it holds (so rewriting the file keeps old rows byte for byte);
// a last line without its newline is a row a killed process left cut short,
// and is dropped. Throws InputError naming the file and line of any other
// line, or the file when it is not a regular file or too large for maxRows;
// RuntimeFailure when it exists but cannot be read.
std::vector<FrameStats> readStatsJsonl(const std::string& path, std::uint64_t maxRows);

// Hex digest of the bytes a scene renders from: its name, and every file the
// loader read for it (`filesRead`, Scene::sourceFiles: the glTF file, then the
// buffers and images its URIs name), names and bytes; for "generated:NAME",
// the name alone (the generator is part of the program's version). Throws
// RuntimeFailure when one of the files cannot be read.
std::string sceneFingerprint(const std::string& scenePathOrGenerated, const std::vector<std::string>& filesRead);

// The frame files in `folder` that the output pattern names but a run of
// `frames` with these settings does not write: an earlier run's, which the
// new run.json and statistics will not describe. Sorted; empty when the
// folder does not exist.
std::vector<std::string> framesOfOtherRuns(const std::string& folder, const OutputSettings& output,
                                           const FrameRange& frames);

// The lock file in every output folder of render, reference and farm merge.
inline constexpr const char* kOutputLockName = ".vplpool.lock";

// The files this program writes into an output folder (docs/cli.md "What
// vplpool writes, and where"): the frames the output pattern names, their
// --check-against difference images and heat maps (<frame>_diff.png,
// <frame>_heat.png), stats.csv, stats.jsonl, run.json, contact_sheet.png,
// report.html, video.mp4. Only these are ever replaced or removed, and only
// their temporary files ("<name>.tmp-<pid>") count as this program's.
bool isOwnOutputName(const OutputSettings& output, const std::string& name);

// Removes from `folder` the regular files this program wrote there
// (isOwnOutputName, and the names in `alsoOurs`), their temporary files of
// processes no longer running, and the lock file; then the folder itself when
// nothing else is left. Returns the names left (another program's files,
// folders, links), sorted; empty when the folder is gone or was not there.
// Throws RuntimeFailure when a file of ours cannot be removed.
std::vector<std::string> removeOwnFiles(const std::string& folder, const OutputSettings& output,
                                        const std::vector<std::string>& alsoOurs = {});

// Which two runs are the same render, stated once (docs/cli.md "--resume",
// docs/farm.md): the members of run.json the images and statistics depend on
// (kRunIdentityKeys: the program, the GL device used, the scene's and the
// look's bytes, the resolved config, the effects decided) agree, apart from
// the values at the JSON pointers a comparison ignores: --resume ignores
// where the files are, the back end asked for and the range's end
// (kResumeIgnores); the chunks of a farm job ignore their frames and folders
// (kChunkIgnores).
inline const std::vector<std::string> kRunIdentityKeys = {
    "vplpool_version", "build_type", "backend",         "gl_renderer", "gl_version",
    "scene_fingerprint", "ocio_fingerprint", "resolved_config", "effects"};
inline const std::vector<std::string> kResumeIgnores = {"/resolved_config/config", "/resolved_config/output/folder",
                                                        "/resolved_config/render/backend", "/resolved_config/frames/end",
                                                        "/resolved_config/frames/selected"};
inline const std::vector<std::string> kChunkIgnores = {"/resolved_config/frames", "/resolved_config/output/folder"};

// The identity of a run: the kRunIdentityKeys members of the run.json text
// `runJson`, as a JSON object text (no member it lacks).
std::string runIdentity(const std::string& runJson);

// Every value in which the JSON object texts `a` and `b` differ, but those at
// the pointers in `ignored` (and below them): "a.b is X <aIs>, Y <bIs>", or
// "is absent <aIs>" where one side lacks it.
std::vector<std::string> renderDifferences(const std::string& a, const std::string& b,
                                           const std::vector<std::string>& ignored, const std::string& aIs,
                                           const std::string& bIs);

struct ResumePoint {
    bool previousRun = false;           // folder/run.json existed
    std::string previousStatus;         // its "status": running, interrupted, complete, failed
    // The frames from the range's start on, in order, each with its stats.jsonl
    // row and every file frameFileNames names; stops at the first frame lacking one.
    std::vector<FrameStats> completed;
};

// Where a run into `folder` continues (--resume). `identityJson` is a JSON
// object of everything the images and statistics depend on (runIdentity of
// the run's record); it and the previous run.json's members of its names and
// of kRunIdentityKeys must agree (renderDifferences), apart from the values at
// the JSON pointers in `ignored` (kResumeIgnores).
// Without run.json there is nothing to resume: previousRun is false.
// Throws InputError naming folder/run.json and every differing value when the
// runs differ, when run.json is not JSON, or when the previous run completed
// frames past frames.end (resuming must not drop rows); InputError or
// RuntimeFailure from readStatsJsonl.
ResumePoint findResumePoint(const std::string& folder, const std::string& identityJson,
                            const std::vector<std::string>& ignored, const OutputSettings& output,
                            const FrameRange& frames);

}  // namespace vpl
