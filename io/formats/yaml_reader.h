#pragma once
// Typed values out of a YAML document, each error naming the file, line and
// column and the value's dotted path ("lights[0].path.keys[2].time"): numbers
// that must be finite and in range, integers, booleans, vectors, and maps
// whose keys are checked against the allowed ones. io/formats/config_yaml.cpp reads
// the config's sections with these.
#include "pipeline/error.h"

#include <glm/glm.hpp>
#include <yaml-cpp/yaml.h>

#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

namespace vpl::yaml {

// One YAML node with what messages need: where it sits and its dotted path
// ("lights[0].path.keys[2].time").
struct Val {
    YAML::Node node;
    SourceLoc where;
    std::string path;
};

// A map's entries in file order, after checking keys against the allowed set.
struct Fields {
    SourceLoc where;
    std::string path;
    std::vector<std::pair<std::string, Val>> entries;
    std::vector<SourceLoc> keyWhere;  // per entry: where its key sits

    const Val* get(const std::string& name) const {
        for (const auto& e : entries)
            if (e.first == name) return &e.second;
        return nullptr;
    }
    const SourceLoc& keyLoc(const std::string& name) const {
        for (std::size_t i = 0; i < entries.size(); ++i)
            if (entries[i].first == name) return keyWhere[i];
        return where;
    }
    bool has(const std::string& name) const { return get(name) != nullptr; }
};

// How a value reads in a message: "nothing", "'abc'", "the string \"abc\"", "a list of 3", "a map".
std::string describe(const YAML::Node& n);
std::string lower(std::string s);

// The readers, for one file's document; each throws InputError at the value.
class Reader {
public:
    explicit Reader(std::string file) : file_(std::move(file)) {}

    SourceLoc loc(const YAML::Node& n, const SourceLoc& fallback) const {
        YAML::Mark m = n.Mark();
        if (m.line < 0 || m.column < 0) return fallback;
        return SourceLoc{file_, m.line + 1, m.column + 1, {}};
    }

    [[noreturn]] void fail(const SourceLoc& where, const std::string& message) const { throw InputError(where, message); }
    [[noreturn]] void fail(const Val& v, const std::string& message) const { throw InputError(v.where, v.path + ": " + message); }

    Val element(const Val& seq, std::size_t i) const {
        YAML::Node n = seq.node[i];
        return Val{n, loc(n, seq.where), seq.path + "[" + std::to_string(i) + "]"};
    }

    // A map's entries; an unknown or duplicate key is an error at the key.
    Fields fields(const Val& v, const std::vector<const char*>& allowed) const;
    std::string scalar(const Val& v, const char* what) const;
    double number(const Val& v) const;  // finite
    float finiteFloat(const Val& v) const;
    // In [lo, hi], or (lo, hi] with loOpen.
    float floatIn(const Val& v, double lo, double hi, bool loOpen = false) const;
    long long integer(const Val& v) const;
    int intIn(const Val& v, long long lo, long long hi) const;
    bool boolean(const Val& v) const;  // true/yes/on, false/no/off
    std::string string(const Val& v) const;  // well-formed UTF-8 (it goes into run.json), else an error
    glm::vec3 vec3(const Val& v) const;
    // A point: vec3 with every coordinate within +-kMaxCoordinate (pipeline/config.h).
    glm::vec3 position(const Val& v) const;
    glm::vec3 nonNegativeVec3(const Val& v) const;
    glm::vec3 nonZeroVec3(const Val& v) const;

    // A list of values, or one value standing for a list of one.
    template <typename T, typename F>
    std::vector<T> listOf(const Val& v, F one) const {
        std::vector<T> out;
        if (!v.node.IsSequence()) {
            out.push_back(one(v));
            return out;
        }
        if (v.node.size() == 0) fail(v, "expected at least one value");
        for (std::size_t i = 0; i < v.node.size(); ++i) out.push_back(one(element(v, i)));
        return out;
    }

protected:
    std::string file_;
};

}  // namespace vpl::yaml
