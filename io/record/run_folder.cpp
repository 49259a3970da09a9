#include "io/record/run_folder.h"

#include "io/record/contact_sheet.h"
#include "io/record/run_report.h"
#include "io/record/video.h"
#include "io/sys/atomic_file.h"
#include "io/sys/regular_file.h"
#include "pipeline/content_hash.h"
#include "pipeline/error.h"
#include "pipeline/sequence.h"

#include <nlohmann/json.hpp>

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

namespace vpl {

namespace {

namespace fs = std::filesystem;

// Adds a file's bytes, read only when it is a regular file (a FIFO put in its place does not block).
void addFile(ContentHash& h, const std::string& path) {
    RegularFileRead problem;
    const int fd = openRegularFile(path, std::numeric_limits<std::uint64_t>::max(), problem);
    if (fd < 0) throw RuntimeFailure("cannot read '" + path + "': it " + problem.why);
    std::vector<char> buf(1 << 20);
    for (;;) {
        const ssize_t n = ::read(fd, buf.data(), buf.size());
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) {
            const int err = errno;
            ::close(fd);
            throw RuntimeFailure("cannot read '" + path + "': " + std::strerror(err));
        }
        if (n == 0) break;
        h.add(buf.data(), size_t(n));
    }
    ::close(fd);
}

// A file of a run folder (run.json, stats.jsonl), read only when it is a regular file
// of at most maxBytes: InputError naming it otherwise (it is the user's folder).
std::string readText(const std::string& path, std::uint64_t maxBytes, const char* what) {
    RegularFileRead r = readRegularFile(path, maxBytes);
    if (r.problem == RegularFileRead::Problem::Unreadable) throw RuntimeFailure("cannot read '" + path + "': it " + r.why);
    if (!r.ok()) throw InputError(SourceLoc{path}, std::string(what) + " " + r.why);
    return std::move(r.bytes);
}

std::string shortJson(const nlohmann::json& j) {
    std::string s = j.dump();
    return s.size() > 80 ? s.substr(0, 77) + "..." : s;
}

// "/a/b" -> "a.b", as the messages name values.
std::string dotted(const std::string& pointer) {
    if (pointer.empty()) return "the record";
    std::string s = pointer.substr(1);
    std::replace(s.begin(), s.end(), '/', '.');
    return s;
}

bool isIgnored(const std::vector<std::string>& ignored, const std::string& pointer) {
    return std::find(ignored.begin(), ignored.end(), pointer) != ignored.end();
}

// Every leaf of `a` and `b` that differs, as "a.b.c is X <aIs>, Y <bIs>".
void collectDifferences(const nlohmann::json& a, const nlohmann::json& b, const std::string& pointer,
                        const std::vector<std::string>& ignored, const std::string& aIs, const std::string& bIs,
                        std::vector<std::string>& out) {
    if (isIgnored(ignored, pointer)) return;
    if (a.is_object() && b.is_object()) {
        for (const auto& [key, value] : a.items()) {
            const std::string child = pointer + "/" + key;
            if (b.contains(key)) collectDifferences(value, b[key], child, ignored, aIs, bIs, out);
            else if (!isIgnored(ignored, child))
                out.push_back(dotted(child) + " is " + shortJson(value) + " " + aIs + ", absent " + bIs);
        }
        for (const auto& [key, value] : b.items()) {
            const std::string child = pointer + "/" + key;
            if (!a.contains(key) && !isIgnored(ignored, child))
                out.push_back(dotted(child) + " is absent " + aIs + ", " + shortJson(value) + " " + bIs);
        }
        return;
    }
    if (a != b) out.push_back(dotted(pointer) + " is " + shortJson(a) + " " + aIs + ", " + shortJson(b) + " " + bIs);
}

}  // namespace

void writeStatsFiles(const std::string& folder, const std::vector<std::string>& passNames,
                     const std::vector<FrameStats>& rows) {
    std::string csv = statsCsvHeader(passNames) + "\n";
    std::string jsonl;
    for (const auto& s : rows) {
        csv += statsCsvRow(s) + "\n";
        jsonl += statsJsonLine(s) + "\n";
    }
    writeFileAtomic(folder + "/stats.csv", csv);
    writeFileAtomic(folder + "/stats.jsonl", jsonl);
}

StatsFiles::StatsFiles(const std::string& folder, const std::vector<std::string>& passNames,
                       const std::vector<FrameStats>& rows) {
    writeStatsFiles(folder, passNames, rows);
    csv_ = std::make_unique<AppendFile>(folder + "/stats.csv");
    jsonl_ = std::make_unique<AppendFile>(folder + "/stats.jsonl");
}

void StatsFiles::append(const FrameStats& row) {
    const std::uint64_t csvBefore = csv_->sizeBytes();
    csv_->append(statsCsvRow(row) + "\n");
    try {
        jsonl_->append(statsJsonLine(row) + "\n");
    } catch (const RuntimeFailure&) {
        // The frame is not complete: stats.csv must not list it either.
        csv_->cutBackTo(csvBefore);
        throw;
    }
}

std::string readRunJsonText(const std::string& path) { return readText(path, kMaxRunJsonBytes, "run.json"); }

std::vector<FrameStats> readStatsJsonl(const std::string& path, std::uint64_t maxRows) {
    std::string text = readText(path, (maxRows + 1) * kMaxStatsRowBytes,
                                ("the statistics of a run of " + std::to_string(maxRows) + " frames").c_str());
    // Rows are appended whole with their newline; a tail without one was cut short by a kill.
    text.erase(text.find_last_of('\n') == std::string::npos ? 0 : text.find_last_of('\n') + 1);
    std::stringstream in(text);
    std::vector<FrameStats> rows;
    int lineNo = 0;
    for (std::string line; std::getline(in, line);) {
        ++lineNo;
        if (line.empty()) continue;
        const SourceLoc where{path, lineNo, 1, {}};
        FrameStats s;
        try {
            // ordered_json keeps the ms_<pass> columns in the file's order.
            const auto j = nlohmann::ordered_json::parse(line);
            s.frame = j.at("frame").get<int>();
            s.timeSec = j.at("time_s").get<double>();
            s.mode = j.at("mode").get<std::string>();
            s.pool.size = j.at("pool_size").get<int>();
            s.pool.added = j.at("vpl_added").get<int>();
            s.pool.removedOccluded = j.at("vpl_removed_occluded").get<int>();
            s.pool.removedAged = j.at("vpl_removed_aged").get<int>();
            s.pool.shadowMaps = j.at("shadow_maps_rendered").get<int>();
            s.pool.unpooled = j.at("unpooled_vpls").get<int>();
            s.frameMs = j.at("frame_ms").get<double>();
            s.pool.meanAge = j.at("vpl_age_mean").get<double>();
            s.pool.maxAge = j.at("vpl_age_max").get<double>();
            s.pool.totalFlux = j.at("vpl_flux_total").get<double>();
            for (const auto& [key, value] : j.items())
                if (key.rfind("ms_", 0) == 0) s.passMs.emplace_back(key.substr(3), value.get<double>());
            s.passesRun = j.at("passes_run").get<std::string>();
            s.passesReused = j.at("passes_reused").get<std::string>();
        } catch (const nlohmann::json::exception& e) {
            throw InputError(where, std::string("not a statistics row: ") + e.what());
        }
        if (statsJsonLine(s) != line)
            throw InputError(where, "not a statistics row as this version writes them (columns or number format differ)");
        rows.push_back(std::move(s));
    }
    return rows;
}

std::string sceneFingerprint(const std::string& scene, const std::vector<std::string>& filesRead) {
    ContentHash h;
    h.add(scene);
    if (scene.rfind("generated:", 0) == 0) return h.hex();
    // Exactly what the loader read, so that a file it decodes a URI to differently than a
    // second parser would (a '+' is a space to it) cannot change unseen.
    for (const auto& file : filesRead) {
        h.add(file);
        addFile(h, file);
    }
    return h.hex();
}

std::vector<std::string> framesOfOtherRuns(const std::string& folder, const OutputSettings& output,
                                           const FrameRange& frames) {
    std::vector<std::string> out;
    std::error_code ec;
    for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        const int frame = frameOfFileName(output, name);
        if (frame < 0) continue;
        const bool png = name.compare(name.size() - 4, 4, ".png") == 0;
        const bool written = frames.writes(frame) && (png ? output.png : output.exr);
        if (!written) out.push_back(name);
    }
    std::sort(out.begin(), out.end());
    return out;
}

bool isOwnOutputName(const OutputSettings& output, const std::string& name) {
    for (const char* suffix : {"_diff.png", "_heat.png"}) {
        const std::size_t n = std::strlen(suffix);
        if (name.size() > n && name.compare(name.size() - n, n, suffix) == 0 &&
            frameOfFileName(output, name.substr(0, name.size() - n) + ".png") >= 0)
            return true;
    }
    return name == "run.json" || name == "stats.csv" || name == "stats.jsonl" || name == kContactSheetName ||
           name == kRunReportName || name == kVideoName || frameOfFileName(output, name) >= 0;
}

std::vector<std::string> removeOwnFiles(const std::string& folder, const OutputSettings& output,
                                        const std::vector<std::string>& alsoOurs) {
    std::error_code ec;
    if (!fs::is_directory(fs::symlink_status(folder, ec))) return {};
    const auto ours = [&](const std::string& name) {
        return isOwnOutputName(output, name) || std::find(alsoOurs.begin(), alsoOurs.end(), name) != alsoOurs.end();
    };
    removeStaleTemporaryFiles(folder, ours);
    std::vector<std::string> left;
    for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        std::error_code typeEc;
        const bool regular = fs::is_regular_file(it->symlink_status(typeEc)) && !typeEc;
        if (!regular || !(ours(name) || name == kOutputLockName)) {
            left.push_back(name);
            continue;
        }
        std::error_code removeEc;
        fs::remove(it->path(), removeEc);
        if (removeEc) throw RuntimeFailure("cannot remove '" + it->path().string() + "': " + removeEc.message());
    }
    if (ec) throw RuntimeFailure("cannot list '" + folder + "': " + ec.message());
    std::sort(left.begin(), left.end());
    if (left.empty()) fs::remove(folder, ec);
    return left;
}

std::string runIdentity(const std::string& runJson) {
    const nlohmann::json run = nlohmann::json::parse(runJson, nullptr, false);
    nlohmann::json id = nlohmann::json::object();
    if (run.is_object())
        for (const std::string& key : kRunIdentityKeys)
            if (run.contains(key)) id[key] = run[key];
    return id.dump();
}

std::vector<std::string> renderDifferences(const std::string& a, const std::string& b,
                                           const std::vector<std::string>& ignored, const std::string& aIs,
                                           const std::string& bIs) {
    std::vector<std::string> out;
    collectDifferences(nlohmann::json::parse(a), nlohmann::json::parse(b), "", ignored, aIs, bIs, out);
    return out;
}

ResumePoint findResumePoint(const std::string& folder, const std::string& identityJson,
                            const std::vector<std::string>& ignored, const OutputSettings& output,
                            const FrameRange& frames) {
    ResumePoint point;
    const std::string runPath = folder + "/run.json";
    if (!fs::exists(runPath)) return point;
    point.previousRun = true;
    const SourceLoc where{runPath};
    const auto before = nlohmann::json::parse(readRunJsonText(runPath), nullptr, false);
    if (!before.is_object()) throw InputError(where, "not a run report (invalid JSON); delete it or render without --resume");
    if (before.contains("status") && before["status"].is_string()) point.previousStatus = before["status"].get<std::string>();

    // The earlier run's identity: its members of this one's names and of kRunIdentityKeys.
    const auto now = nlohmann::json::parse(identityJson);
    nlohmann::json earlier = nlohmann::json::object();
    for (const auto& [key, value] : before.items())
        if (now.contains(key) || std::find(kRunIdentityKeys.begin(), kRunIdentityKeys.end(), key) != kRunIdentityKeys.end())
            earlier[key] = value;
    const std::vector<std::string> differences =
        renderDifferences(identityJson, earlier.dump(), ignored, "now", "in run.json");
    if (!differences.empty()) {
        std::string msg = "cannot resume: this folder holds a different render (";
        for (size_t i = 0; i < differences.size(); ++i) msg += (i ? "; " : "") + differences[i];
        throw InputError(where, msg + "); render into another folder, or without --resume to replace it");
    }

    const std::string statsPath = folder + "/stats.jsonl";
    if (!fs::exists(statsPath)) return point;
    const auto rows = readStatsJsonl(statsPath, std::uint64_t(frames.count()));
    int lastFrame = frames.start - 1;
    for (const auto& row : rows) lastFrame = std::max(lastFrame, row.frame);
    if (lastFrame > frames.end)
        throw InputError(where, "cannot resume: the earlier run finished frame " + std::to_string(lastFrame) +
                                    ", past the last frame asked for now (" + std::to_string(frames.end) +
                                    "); resume with a range that ends at " + std::to_string(lastFrame) + " or later");
    for (size_t i = 0; i < rows.size(); ++i) {
        // A selection may grow at its end (0-99:5 after 0-49:5), not change the frames already written.
        if (int(i) >= frames.count() || rows[i].frame != frames.at(int(i)))
            throw InputError(where, "cannot resume: the earlier run's frame " + std::to_string(rows[i].frame) +
                                        " is not the frame this run's selection (" + frameSelectionSpec(frames) +
                                        ") writes " + (i == 0 ? "first" : "after frame " + std::to_string(rows[i - 1].frame)) +
                                        "; resume with the earlier run's --frames, or render without --resume");
        const int frame = rows[i].frame;
        bool filesThere = true;
        for (const auto& name : frameFileNames(output, frame)) {
            std::error_code ec;
            const fs::path file = fs::path(folder) / name;
            // Files are renamed into place whole, so one that exists with content is complete.
            if (!fs::is_regular_file(file, ec) || fs::file_size(file, ec) == 0 || ec) filesThere = false;
        }
        if (!filesThere) break;
        point.completed.push_back(rows[i]);
    }
    return point;
}

}  // namespace vpl
