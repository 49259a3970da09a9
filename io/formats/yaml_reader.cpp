#include "io/formats/yaml_reader.h"

#include "pipeline/config.h"
#include "pipeline/text.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>

namespace vpl::yaml {

namespace {

std::string join(const std::vector<const char*>& names, const char* sep) {
    std::string s;
    for (const char* n : names) {
        if (!s.empty()) s += sep;
        s += n;
    }
    return s;
}

}  // namespace

std::string describe(const YAML::Node& n) {
    switch (n.Type()) {
        case YAML::NodeType::Null: return "nothing";
        case YAML::NodeType::Scalar: {
            bool quoted = n.Tag() == "!";
            std::string s = n.Scalar();
            if (s.size() > 40) s = s.substr(0, 37) + "...";
            return quoted ? "the string \"" + s + "\"" : "'" + s + "'";
        }
        case YAML::NodeType::Sequence: return "a list of " + std::to_string(n.size());
        case YAML::NodeType::Map: return "a map";
        default: return "an undefined value";
    }
}

std::string lower(std::string s) {
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

Fields Reader::fields(const Val& v, const std::vector<const char*>& allowed) const {
    std::string allowedList = join(allowed, ", ");
    if (!v.node.IsMap())
        fail(v, "expected a map with keys " + allowedList + ", got " + describe(v.node));
    Fields f;
    f.where = v.where;
    f.path = v.path;
    for (auto it = v.node.begin(); it != v.node.end(); ++it) {
        YAML::Node key = it->first;
        SourceLoc keyWhere = loc(key, v.where);
        if (!key.IsScalar()) fail(keyWhere, (v.path.empty() ? "" : v.path + ": ") + "map keys must be plain names");
        std::string name = key.Scalar();
        std::string fullPath = v.path.empty() ? name : v.path + "." + name;
        bool known = std::any_of(allowed.begin(), allowed.end(), [&](const char* a) { return name == a; });
        if (!known) {
            std::string inside = v.path.empty() ? "at the top level" : "in " + v.path;
            std::string hint = name == "<<" ? " (YAML merge keys are not supported)" : "";
            fail(keyWhere, "unknown key '" + name + "' " + inside + hint + "; allowed keys: " + allowedList);
        }
        for (std::size_t i = 0; i < f.entries.size(); ++i) {
            if (f.entries[i].first == name)
                fail(keyWhere, "duplicate key '" + fullPath + "' (first at line " +
                                   std::to_string(f.keyWhere[i].line) + ")");
        }
        YAML::Node value = it->second;
        // A key with nothing after it is a null whose mark points past the line: blame the key.
        SourceLoc valueWhere = value.IsNull() ? keyWhere : loc(value, keyWhere);
        f.entries.push_back({name, Val{value, valueWhere, fullPath}});
        f.keyWhere.push_back(keyWhere);
    }
    return f;
}

std::string Reader::scalar(const Val& v, const char* what) const {
    if (v.node.IsNull()) fail(v, std::string("has no value; expected ") + what);
    if (!v.node.IsScalar()) fail(v, std::string("expected ") + what + ", got " + describe(v.node));
    return v.node.Scalar();
}

double Reader::number(const Val& v) const {
    std::string s = scalar(v, "a number");
    const std::string& tag = v.node.Tag();
    if (tag == "!" || (tag.size() >= 4 && tag.compare(tag.size() - 4, 4, ":str") == 0))
        fail(v, "expected a number, got " + describe(v.node));
    std::string l = lower(s);
    if (l == ".nan" || l == ".inf" || l == "-.inf" || l == "+.inf")
        fail(v, "must be a finite number, got " + s);
    const char* begin = s.c_str();
    char* end = nullptr;
    errno = 0;
    double d = std::strtod(begin, &end);
    if (end == begin || *end != '\0' || std::isspace(static_cast<unsigned char>(s[0])))
        fail(v, "expected a number, got " + describe(v.node));
    if (!std::isfinite(d) || (errno == ERANGE && std::fabs(d) > 1.0))
        fail(v, "must be a finite number, got " + s);
    return d;
}

float Reader::finiteFloat(const Val& v) const {
    double d = number(v);
    if (std::fabs(d) > double(std::numeric_limits<float>::max())) fail(v, "is too large: " + v.node.Scalar());
    return float(d);
}

float Reader::floatIn(const Val& v, double lo, double hi, bool loOpen) const {
    double d = number(v);
    bool ok = (loOpen ? d > lo : d >= lo) && d <= hi;
    if (!ok) {
        std::ostringstream msg;
        msg << "must be in " << (loOpen ? "(" : "[") << lo << ", " << hi << "], got " << v.node.Scalar();
        fail(v, msg.str());
    }
    // Above an open bound of 0 but too small for a float (1e-45): it would become 0 or a denormal.
    if (loOpen && d != 0 && std::fabs(float(d)) < std::numeric_limits<float>::min())
        fail(v, "is too small, got " + v.node.Scalar() + " (the smallest value taken is about 1.2e-38)");
    return float(d);
}

long long Reader::integer(const Val& v) const {
    std::string s = scalar(v, "an integer");
    if (v.node.Tag() == "!") fail(v, "expected an integer, got " + describe(v.node));
    const char* begin = s.c_str();
    char* end = nullptr;
    errno = 0;
    long long n = std::strtoll(begin, &end, 10);
    if (end == begin || *end != '\0' || std::isspace(static_cast<unsigned char>(s[0]))) {
        std::string l = lower(s);
        if (l == ".nan" || l == ".inf" || l == "-.inf" || l == "+.inf") fail(v, "must be a finite integer, got " + s);
        fail(v, "expected an integer, got " + describe(v.node));
    }
    if (errno == ERANGE) fail(v, "is out of range: " + s);
    return n;
}

int Reader::intIn(const Val& v, long long lo, long long hi) const {
    long long n = integer(v);
    if (n < lo || n > hi)
        fail(v, "must be in " + std::to_string(lo) + ".." + std::to_string(hi) + ", got " + std::to_string(n));
    return int(n);
}

bool Reader::boolean(const Val& v) const {
    std::string s = scalar(v, "true or false");
    std::string l = lower(s);
    if (v.node.Tag() != "!") {
        if (l == "true" || l == "yes" || l == "on") return true;
        if (l == "false" || l == "no" || l == "off") return false;
    }
    fail(v, "expected true or false, got " + describe(v.node));
}

std::string Reader::string(const Val& v) const {
    std::string s = scalar(v, "a string");
    if (!isUtf8(s)) fail(v, "is not UTF-8 text (\"" + printableText(s) + "\"): write the config in UTF-8");
    return s;
}

glm::vec3 Reader::position(const Val& v) const {
    const glm::vec3 p = vec3(v);
    for (std::size_t i = 0; i < 3; ++i)
        if (std::fabs(double(p[int(i)])) > kMaxCoordinate) {
            std::ostringstream msg;
            msg << "is too far from the origin: " << element(v, i).node.Scalar() << " on an axis, past the "
                << kMaxCoordinate << " a position may lie within";
            fail(element(v, i), msg.str());
        }
    return p;
}

glm::vec3 Reader::vec3(const Val& v) const {
    if (!v.node.IsSequence() || v.node.size() != 3)
        fail(v, "expected [x, y, z] (3 numbers), got " + describe(v.node));
    glm::vec3 out;
    for (std::size_t i = 0; i < 3; ++i) out[int(i)] = finiteFloat(element(v, i));
    return out;
}

glm::vec3 Reader::nonNegativeVec3(const Val& v) const {
    if (!v.node.IsSequence() || v.node.size() != 3)
        fail(v, "expected [r, g, b] (3 numbers), got " + describe(v.node));
    glm::vec3 out;
    for (std::size_t i = 0; i < 3; ++i) {
        Val e = element(v, i);
        out[int(i)] = finiteFloat(e);
        if (out[int(i)] < 0.f) fail(e, "must be >= 0, got " + e.node.Scalar());
    }
    return out;
}

glm::vec3 Reader::nonZeroVec3(const Val& v) const {
    glm::vec3 d = vec3(v);
    if (glm::length(d) < 1e-6f) fail(v, "must not be the zero vector");
    return d;
}

}  // namespace vpl::yaml
