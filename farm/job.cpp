#include "farm/job.h"

#include "io/sys/regular_file.h"
#include "pipeline/error.h"
#include "pipeline/sequence.h"

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace vpl {

namespace fs = std::filesystem;

namespace {

constexpr int kFarmJobVersion = 1;

std::string absolute(const std::string& path) { return path.empty() ? path : fs::absolute(path).lexically_normal().string(); }

// A task runs on another node, maybe in another folder: every path it is given is absolute.
ConfigOverrides withAbsolutePaths(ConfigOverrides o) {
    if (!o.scene.empty() && o.scene.rfind("generated:", 0) != 0) o.scene = absolute(o.scene);
    o.out = absolute(o.out);
    o.ocioConfig = absolute(o.ocioConfig);
    for (auto& f : o.allowFolders) f = absolute(f);
    return o;
}

}  // namespace

std::vector<FrameRange> splitFrames(const FrameRange& frames, int chunk) {
    std::vector<FrameRange> out;
    for (int i = 0; i < frames.count(); i += chunk) {
        const int last = std::min(i + chunk, frames.count()) - 1;
        FrameRange r = frames;
        r.start = frames.at(i);
        r.end = frames.at(last);
        r.picked.clear();
        if (r.end - r.start != last - i)  // gaps: list the frames it writes
            for (int k = i; k <= last; ++k) r.picked.push_back(frames.at(k));
        out.push_back(r);
    }
    return out;
}

std::vector<FarmTask> tasksOfConfig(int configIndex, const std::string& outputFolder, const FrameRange& frames,
                                    int chunk) {
    std::vector<FarmTask> tasks;
    for (const FrameRange& r : splitFrames(frames, chunk)) {
        FarmTask t;
        t.config = configIndex;
        t.frames = frameSelectionSpec(r);
        t.firstFrame = r.start;
        t.lastFrame = r.end;
        t.folder = outputFolder + "/chunks/frames_" + std::to_string(r.start) + "-" + std::to_string(r.end);
        tasks.push_back(t);
    }
    return tasks;
}

FarmJob planFarmJob(const std::vector<std::string>& configs, const ConfigOverrides& overrides, int chunk,
                    const std::string& jobFolder, const std::string& binary,
                    const std::function<void(const Config&, const std::string& path)>& check) {
    if (chunk < 1) throw InputError(SourceLoc{"--chunk"}, "expected at least 1 frame per task, got " + std::to_string(chunk));
    if (configs.size() > 1 && !overrides.out.empty())
        throw InputError(SourceLoc{"--out"}, "--out names one folder; with several configs, set output.folder in each");
    FarmJob job;
    job.jobFolder = absolute(jobFolder);
    job.binary = binary;
    job.chunk = chunk;
    std::map<std::string, std::string> owners;  // output folder -> the config that writes it
    const std::vector<std::string> paths = configs.empty() ? std::vector<std::string>{""} : configs;
    std::vector<Config> resolved;
    std::size_t taskCount = 0;
    for (const std::string& path : paths) {
        const Config cfg = configFromCommandLine(path, overrides);
        // Counted before any task is made: a million-frame range in chunks of 1 is refused, not allocated.
        taskCount += (std::size_t(cfg.frames.count()) + std::size_t(chunk) - 1) / std::size_t(chunk);
        if (taskCount > kMaxFarmTasks)
            throw InputError(SourceLoc{"--chunk"}, "the job would have " + std::string(resolved.size() + 1 < paths.size() ? "over " : "") +
                                                       std::to_string(taskCount) + " tasks, more than the " +
                                                       std::to_string(kMaxFarmTasks) +
                                                       " one job may hold: give a larger --chunk, or fewer frames "
                                                       "(a Slurm array takes 1001 tasks by default: MaxArraySize)");
        resolved.push_back(cfg);
    }
    for (std::size_t i = 0; i < paths.size(); ++i) {
        const std::string& path = paths[i];
        const Config& cfg = resolved[i];
        FarmConfig fc;
        fc.config = absolute(path);
        fc.overrides = withAbsolutePaths(overrides);
        fc.outputFolder = absolute(cfg.output.folder);
        fc.frames = frameSelectionSpec(cfg.frames);
        fc.sequenceStart = cfg.frames.sequenceStart();
        const std::string name = path.empty() ? "the default config" : path;
        if (const auto it = owners.find(fc.outputFolder); it != owners.end())
            throw InputError(cfg.output.folderWhere, "writes into " + fc.outputFolder + ", as " + it->second +
                                                         " does: give each config an output folder of its own");
        owners[fc.outputFolder] = name;
        if (check) check(cfg, path);
        for (FarmTask& t : tasksOfConfig(int(job.configs.size()), fc.outputFolder, cfg.frames, chunk))
            job.tasks.push_back(std::move(t));
        job.configs.push_back(fc);
    }
    return job;
}

Config jobConfig(const FarmJob& job, int c) {
    const FarmConfig& fc = job.configs[std::size_t(c)];
    const SourceLoc where{job.jobFolder + "/" + kFarmTasksName};
    const std::string name = fc.config.empty() ? "the default config" : fc.config;
    Config cfg = configFromCommandLine(fc.config, fc.overrides);
    const auto differs = [&](const std::string& what, const std::string& job, const std::string& now) {
        return InputError(where, "/configs/" + std::to_string(c) + ": the job's " + what + " is " + job + ", but " +
                                     name + " gives " + now +
                                     " now: the job file or the config was edited since the job was prepared; "
                                     "prepare the job again");
    };
    if (absolute(cfg.output.folder) != fc.outputFolder)
        throw differs("output folder", fc.outputFolder, absolute(cfg.output.folder));
    if (frameSelectionSpec(cfg.frames) != fc.frames) throw differs("frames", fc.frames, frameSelectionSpec(cfg.frames));
    if (cfg.frames.sequenceStart() != fc.sequenceStart)
        throw differs("first frame", std::to_string(fc.sequenceStart), std::to_string(cfg.frames.sequenceStart()));
    // Never trust a folder read back: every task of this config is the one its frames give.
    const std::vector<FarmTask> expected = tasksOfConfig(c, fc.outputFolder, cfg.frames, job.chunk);
    std::size_t k = 0;
    for (std::size_t i = 0; i < job.tasks.size(); ++i) {
        const FarmTask& t = job.tasks[i];
        if (t.config != c) continue;
        const bool same = k < expected.size() && t.frames == expected[k].frames && t.folder == expected[k].folder &&
                          t.firstFrame == expected[k].firstFrame && t.lastFrame == expected[k].lastFrame;
        if (!same)
            throw InputError(where, "/tasks/" + std::to_string(i) + " (folder " + t.folder +
                                        ") is not a task of " + name + " in chunks of " + std::to_string(job.chunk) +
                                        (k < expected.size() ? " (its task " + std::to_string(k) + " renders frames " +
                                                                   expected[k].frames + " into " + expected[k].folder + ")"
                                                             : "") +
                                        ": the job file was edited; prepare the job again");
        ++k;
    }
    if (k != expected.size())
        throw InputError(where, "lists " + std::to_string(k) + " tasks of " + name + ", whose frames make " +
                                    std::to_string(expected.size()) + ": prepare the job again");
    cfg.output.folder = fc.outputFolder;
    cfg.frames.origin = fc.sequenceStart;
    return cfg;
}

ConfigOverrides taskOverrides(const FarmJob& job, const FarmTask& t) {
    ConfigOverrides o = job.configs[std::size_t(t.config)].overrides;
    o.frames = t.frames;
    o.out = t.folder;
    o.sequenceStart = job.configs[std::size_t(t.config)].sequenceStart;
    return o;
}

nlohmann::json overridesJson(const ConfigOverrides& o) {
    nlohmann::json j = {{"scene", o.scene},           {"frames", o.frames},         {"resolution", o.resolution},
                        {"mode", o.mode},             {"backend", o.backend},       {"out", o.out},
                        {"exr", o.exr},               {"ocio_config", o.ocioConfig}, {"ocio_display", o.ocioDisplay},
                        {"ocio_view", o.ocioView},    {"no_reuse", o.noReuse},      {"allow_folders", o.allowFolders}};
    const auto optional = [&](const char* key, const auto& v) {
        if (v) j[key] = *v;
    };
    optional("turntable", o.turntable);
    optional("seed", o.seed);
    optional("vpls", o.vpls);
    optional("interleave", o.interleave);
    optional("near_field_rays", o.nearFieldRays);
    optional("exposure", o.exposure);
    optional("tonemap", o.toneMap);
    optional("effects", o.effects);
    optional("sequence_start", o.sequenceStart);
    return j;
}

ConfigOverrides overridesFromJson(const nlohmann::json& j, const std::string& where) {
    if (!j.is_object()) throw InputError(SourceLoc{where}, "expected an object of command-line overrides");
    ConfigOverrides o;
    const auto get = [&](const char* key, auto& out) {
        if (!j.contains(key)) return;
        try {
            j.at(key).get_to(out);
        } catch (const nlohmann::json::exception&) {
            throw InputError(SourceLoc{where + "/" + key}, "has the wrong type");
        }
    };
    const auto getOptional = [&](const char* key, auto& out) {
        if (!j.contains(key)) return;
        typename std::remove_reference_t<decltype(out)>::value_type v{};
        get(key, v);
        out = v;
    };
    get("scene", o.scene);
    get("frames", o.frames);
    get("resolution", o.resolution);
    get("mode", o.mode);
    get("backend", o.backend);
    get("out", o.out);
    get("exr", o.exr);
    get("ocio_config", o.ocioConfig);
    get("ocio_display", o.ocioDisplay);
    get("ocio_view", o.ocioView);
    get("no_reuse", o.noReuse);
    get("allow_folders", o.allowFolders);
    getOptional("turntable", o.turntable);
    getOptional("seed", o.seed);
    getOptional("vpls", o.vpls);
    getOptional("interleave", o.interleave);
    getOptional("near_field_rays", o.nearFieldRays);
    getOptional("exposure", o.exposure);
    getOptional("tonemap", o.toneMap);
    getOptional("effects", o.effects);
    getOptional("sequence_start", o.sequenceStart);
    return o;
}

std::string farmJobJson(const FarmJob& job) {
    nlohmann::json configs = nlohmann::json::array(), tasks = nlohmann::json::array();
    for (const FarmConfig& c : job.configs)
        configs.push_back({{"config", c.config},
                           {"overrides", overridesJson(c.overrides)},
                           {"output_folder", c.outputFolder},
                           {"frames", c.frames},
                           {"sequence_start", c.sequenceStart}});
    for (const FarmTask& t : job.tasks)
        tasks.push_back({{"config", t.config},
                         {"frames", t.frames},
                         {"folder", t.folder},
                         {"first_frame", t.firstFrame},
                         {"last_frame", t.lastFrame}});
    const nlohmann::json j = {{"vplpool_farm_job", kFarmJobVersion},
                              {"job_folder", job.jobFolder},
                              {"binary", job.binary},
                              {"chunk", job.chunk},
                              {"configs", configs},
                              {"tasks", tasks}};
    return j.dump(2) + "\n";
}

FarmJob readFarmJob(const std::string& jobFolder) {
    const std::string path = jobFolder + "/" + kFarmTasksName;
    const RegularFileRead file = readRegularFile(path, kMaxFarmJobBytes);
    if (file.problem == RegularFileRead::Problem::Missing)
        throw InputError(SourceLoc{path}, "does not exist: is " + jobFolder + " a job folder `vplpool farm` wrote?");
    if (!file.ok()) throw InputError(SourceLoc{path}, file.why + ": not a job file `vplpool farm` wrote");
    const nlohmann::json j = nlohmann::json::parse(file.bytes, nullptr, false);
    if (j.is_discarded() || !j.is_object()) throw InputError(SourceLoc{path}, "is not JSON");
    if (!j.contains("vplpool_farm_job") || j["vplpool_farm_job"] != kFarmJobVersion)
        throw InputError(SourceLoc{path}, "is not a farm job of this vplpool (vplpool_farm_job " +
                                              std::to_string(kFarmJobVersion) + ")");
    // Each value read at its JSON pointer, so a wrong one is named where it is.
    const auto at = [&](const nlohmann::json& obj, const std::string& pointer, const char* key) -> const nlohmann::json& {
        if (!obj.is_object() || !obj.contains(key))
            throw InputError(SourceLoc{path}, pointer + "/" + key + " is missing: not a job file this vplpool wrote");
        return obj[key];
    };
    const auto str = [&](const nlohmann::json& obj, const std::string& pointer, const char* key) {
        const nlohmann::json& v = at(obj, pointer, key);
        if (!v.is_string()) throw InputError(SourceLoc{path}, pointer + "/" + key + " is not a string");
        return v.get<std::string>();
    };
    const auto integer = [&](const nlohmann::json& obj, const std::string& pointer, const char* key) {
        const nlohmann::json& v = at(obj, pointer, key);
        if (!v.is_number_integer() || v.get<long long>() < 0 || v.get<long long>() > 1000000000)
            throw InputError(SourceLoc{path}, pointer + "/" + key + " is not a count from 0 to 1000000000");
        return int(v.get<long long>());
    };
    const auto list = [&](const char* key) -> const nlohmann::json& {
        const nlohmann::json& v = at(j, "", key);
        if (!v.is_array()) throw InputError(SourceLoc{path}, std::string("/") + key + " is not a list");
        if (v.empty()) throw InputError(SourceLoc{path}, std::string("/") + key + " is empty: a job has at least one");
        if (v.size() > kMaxFarmTasks)
            throw InputError(SourceLoc{path}, std::string("/") + key + " holds more than " +
                                                  std::to_string(kMaxFarmTasks) + " entries");
        return v;
    };
    FarmJob job;
    job.jobFolder = str(j, "", "job_folder");
    job.binary = str(j, "", "binary");
    job.chunk = integer(j, "", "chunk");
    if (job.chunk < 1) throw InputError(SourceLoc{path}, "/chunk is 0: a task renders at least one frame");
    const nlohmann::json& configs = list("configs");
    for (std::size_t i = 0; i < configs.size(); ++i) {
        const std::string p = "/configs/" + std::to_string(i);
        const nlohmann::json& c = configs[i];
        FarmConfig fc;
        fc.config = str(c, p, "config");
        fc.overrides = overridesFromJson(at(c, p, "overrides"), path + " " + p + "/overrides");
        fc.outputFolder = str(c, p, "output_folder");
        fc.frames = str(c, p, "frames");
        fc.sequenceStart = integer(c, p, "sequence_start");
        job.configs.push_back(fc);
    }
    const nlohmann::json& tasks = list("tasks");
    for (std::size_t i = 0; i < tasks.size(); ++i) {
        const std::string p = "/tasks/" + std::to_string(i);
        const nlohmann::json& t = tasks[i];
        FarmTask ft;
        ft.config = integer(t, p, "config");
        ft.frames = str(t, p, "frames");
        ft.folder = str(t, p, "folder");
        ft.firstFrame = integer(t, p, "first_frame");
        ft.lastFrame = integer(t, p, "last_frame");
        if (ft.config >= int(job.configs.size()))
            throw InputError(SourceLoc{path}, p + " is a task of config " + std::to_string(ft.config) +
                                                  ", which the job does not list");
        job.tasks.push_back(ft);
    }
    return job;
}

}  // namespace vpl
