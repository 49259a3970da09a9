#pragma once
// `farm merge` of one config of a job (docs/farm.md "The merge"): all or
// nothing, in three steps, each of which a kill can stop and a merge run again
// finishes or undoes:
// 1. Check. Every chunk of the config is complete (its run.json says so, its
//    statistics list its frames, every frame file is there, no task holds its
//    folder's lock) and was rendered alike. Nothing is written.
// 2. Stage. Everything the output folder will hold is put together in
//    OUTPUT/.vplpool-merge: the chunks' frames (hard links: no copy), the
//    statistics of the whole sequence, the contact sheet, report.html and
//    run.json. Every place in OUTPUT must take a regular file. A merge stopped
//    here changed nothing in OUTPUT; the next one discards the staging folder
//    (only the files this program wrote there) and stages again.
// 3. Commit. A COMMIT file in the staging folder marks the merge as decided;
//    then each staged file is renamed into OUTPUT, the chunk folders lose the
//    files this program wrote (only those: io/record/run_folder.h isOwnOutputName),
//    and run.json, saying "complete", is renamed in last. A merge stopped here
//    is finished by the next one, which finds COMMIT before anything else.
// The output folder is locked (its .vplpool.lock) throughout.
#include "farm/job.h"

#include <vector>

namespace vpl {

// What keeps a config from merging: tasks to resubmit, tasks still running.
struct MergeWaiting {
    std::vector<int> resubmit, running;
    bool empty() const { return resubmit.empty() && running.empty(); }
};

// Merges config `c` of the job (its config checked against the job with
// jobConfig); returns the tasks that keep it from merging (empty: merged, or
// merged before). Throws InputError for a job or chunk this program did not
// write, RuntimeFailure when the output folder cannot take the files; a
// failure before the commit leaves the output folder as it was.
MergeWaiting mergeConfig(const FarmJob& job, int c);

// True when this job's merge of config `c` is complete: the output folder's
// run.json says "complete" for this job folder, and no commit is unfinished.
bool mergedByJob(const FarmJob& job, int c);

// True when a merge of config `c` was committed and not finished (stopped
// part way): `farm merge` finishes it.
bool mergeUnfinished(const FarmJob& job, int c);

}  // namespace vpl
