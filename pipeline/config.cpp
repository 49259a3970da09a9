#include "pipeline/config.h"

#include <cmath>
#include <cstdint>

namespace vpl {

const char* toString(RenderMode m) {
    switch (m) {
        case RenderMode::Direct: return "direct";
        case RenderMode::Rsm: return "rsm";
        case RenderMode::Pooled: return "pooled";
        case RenderMode::AllSm: return "allsm";
    }
    return "?";
}

const char* toString(Backend b) {
    switch (b) {
        case Backend::Auto: return "auto";
        case Backend::Egl: return "egl";
        case Backend::OSMesa: return "osmesa";
    }
    return "?";
}

const char* toString(ToneMap t) {
    switch (t) {
        case ToneMap::Aces: return "aces";
        case ToneMap::Reinhard: return "reinhard";
        case ToneMap::Clamp: return "clamp";
        case ToneMap::PbrNeutral: return "pbr_neutral";
    }
    return "?";
}

const char* toString(LightType t) {
    switch (t) {
        case LightType::Point: return "point";
        case LightType::Spot: return "spot";
        case LightType::Directional: return "directional";
    }
    return "?";
}

namespace {

// Looks `s` up among every value of an enum by its toString name (exact, lower case).
template <class E, std::size_t N>
bool parseByName(const std::string& s, const E (&all)[N], E& out) {
    for (E e : all) {
        if (s == toString(e)) {
            out = e;
            return true;
        }
    }
    return false;
}

}  // namespace

bool parseRenderMode(const std::string& s, RenderMode& out) {
    static const RenderMode all[] = {RenderMode::Direct, RenderMode::Rsm, RenderMode::Pooled, RenderMode::AllSm};
    return parseByName(s, all, out);
}

bool parseBackend(const std::string& s, Backend& out) {
    static const Backend all[] = {Backend::Auto, Backend::Egl, Backend::OSMesa};
    return parseByName(s, all, out);
}

bool parseToneMap(const std::string& s, ToneMap& out) {
    static const ToneMap all[] = {ToneMap::Aces, ToneMap::Reinhard, ToneMap::Clamp, ToneMap::PbrNeutral};
    return parseByName(s, all, out);
}

bool parseSeed(const std::string& s, std::uint64_t& out) {
    if (s.empty() || s.size() > 20) return false;
    std::uint64_t n = 0;
    for (char c : s) {
        if (c < '0' || c > '9') return false;
        const std::uint64_t digit = std::uint64_t(c - '0');
        if (n > (UINT64_MAX - digit) / 10) return false;  // past 2^64-1
        n = n * 10 + digit;
    }
    out = n;
    return true;
}

double TurntableSpec::angleRad(int frame) const {
    constexpr double kTwoPi = 6.283185307179586;
    const double turns = double(frame - startFrame) / periodFrames;
    double a = double(startRad) + kTwoPi * (turns - std::floor(turns));
    a -= kTwoPi * std::floor(a / kTwoPi);
    return a;
}

}  // namespace vpl
