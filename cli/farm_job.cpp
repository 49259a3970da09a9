#include "cli/farm_job.h"

#include "pipeline/error.h"
#include "pipeline/sequence.h"

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace vpl::cli {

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

FarmJob planFarmJob(const std::vector<std::string>& configs, const ConfigOverrides& overrides, int chunk,
                    const std::string& jobFolder, const std::string& binary) {
    if (chunk < 1) throw InputError(SourceLoc{"--chunk"}, "expected at least 1 frame per task, got " + std::to_string(chunk));
    if (configs.size() > 1 && !overrides.out.empty())
        throw InputError(SourceLoc{"--out"}, "--out names one folder; with several configs, set output.folder in each");
    FarmJob job;
    job.jobFolder = absolute(jobFolder);
    job.binary = binary;
    job.chunk = chunk;
    std::map<std::string, std::string> owners;  // output folder -> the config that writes it
    const std::vector<std::string> paths = configs.empty() ? std::vector<std::string>{""} : configs;
    for (const std::string& path : paths) {
        const Config cfg = configFromCommandLine(path, overrides);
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
        for (const FrameRange& r : splitFrames(cfg.frames, chunk)) {
            FarmTask t;
            t.config = int(job.configs.size());
            t.frames = frameSelectionSpec(r);
            t.firstFrame = r.start;
            t.lastFrame = r.end;
            t.folder = fc.outputFolder + "/chunks/frames_" + std::to_string(r.start) + "-" + std::to_string(r.end);
            job.tasks.push_back(t);
        }
        job.configs.push_back(fc);
    }
    return job;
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
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(SourceLoc{path}, "cannot be read: is " + jobFolder + " a job folder `vplpool farm` wrote?");
    std::stringstream text;
    text << in.rdbuf();
    const nlohmann::json j = nlohmann::json::parse(text.str(), nullptr, false);
    if (j.is_discarded() || !j.is_object()) throw InputError(SourceLoc{path}, "is not JSON");
    if (j.value("vplpool_farm_job", 0) != kFarmJobVersion)
        throw InputError(SourceLoc{path}, "is not a farm job of this vplpool (vplpool_farm_job " +
                                              std::to_string(kFarmJobVersion) + ")");
    FarmJob job;
    try {
        job.jobFolder = j.at("job_folder").get<std::string>();
        job.binary = j.at("binary").get<std::string>();
        job.chunk = j.at("chunk").get<int>();
        const auto& configs = j.at("configs");
        for (std::size_t i = 0; i < configs.size(); ++i) {
            const auto& c = configs.at(i);
            FarmConfig fc;
            fc.config = c.at("config").get<std::string>();
            fc.overrides = overridesFromJson(c.at("overrides"), path + " /configs/" + std::to_string(i) + "/overrides");
            fc.outputFolder = c.at("output_folder").get<std::string>();
            fc.frames = c.at("frames").get<std::string>();
            fc.sequenceStart = c.at("sequence_start").get<int>();
            job.configs.push_back(fc);
        }
        for (const auto& t : j.at("tasks")) {
            FarmTask ft;
            ft.config = t.at("config").get<int>();
            ft.frames = t.at("frames").get<std::string>();
            ft.folder = t.at("folder").get<std::string>();
            ft.firstFrame = t.at("first_frame").get<int>();
            ft.lastFrame = t.at("last_frame").get<int>();
            if (ft.config < 0 || ft.config >= int(job.configs.size()))
                throw InputError(SourceLoc{path}, "task of config " + std::to_string(ft.config) + ", which it does not list");
            job.tasks.push_back(ft);
        }
    } catch (const nlohmann::json::exception& e) {
        throw InputError(SourceLoc{path}, std::string("is not a farm job this vplpool wrote: ") + e.what());
    }
    return job;
}

}  // namespace vpl::cli
