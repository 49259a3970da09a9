// Sweep grids and the Pareto front (see sweep.h).
#include "pipeline/sweep.h"

#include <cmath>
#include <cstdio>
#include <set>

namespace vpl {

namespace {

template <typename T>
std::vector<T> orBase(const std::vector<T>& values, T base) {
    return values.empty() ? std::vector<T>{base} : values;
}

std::string number(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

}  // namespace

std::vector<SweepRun> expandSweep(const RenderSettings& base, const SweepSpec& spec) {
    const std::vector<RenderMode> modes =
        spec.modes.empty() ? std::vector<RenderMode>{RenderMode::Rsm, RenderMode::Pooled, RenderMode::AllSm} : spec.modes;
    std::vector<SweepRun> out;
    std::set<std::string> seen;
    for (RenderMode mode : modes) {
        const bool pooled = mode == RenderMode::Pooled;
        const bool shadowed = pooled || mode == RenderMode::AllSm;
        const bool indirect = mode != RenderMode::Direct;
        for (int vpls : orBase(spec.vpls, base.vplCount))
            for (int unpooled : orBase(spec.unpooledVpls, base.unpooledVpls))
                for (int minRemoved : orBase(spec.poolMinRemoved, base.poolMinRemoved))
                    for (int maxAdded : orBase(spec.poolMaxAdded, base.poolMaxAdded))
                        for (int smSize : orBase(spec.vplShadowMapSize, base.vplShadowMapSize))
                            for (int rsmSize : orBase(spec.rsmSize, base.rsmSize))
                                for (float clamp : orBase(spec.indirectClamp, base.indirectClamp))
                                    for (bool tiled : orBase(spec.tiled, base.tiled))
                                    for (int interleave : orBase(spec.interleave, base.interleave))
                                    for (int nearField : orBase(spec.nearFieldRays, base.nearFieldRays))
                                    for (int envLights : orBase(spec.environmentLights, base.environmentLights)) {
                                        RenderSettings s = base;
                                        s.mode = mode;
                                        s.environmentLights = envLights;  // every mode lights with them
                                        // Settings a mode ignores keep the base value, so duplicates collapse.
                                        if (indirect) {
                                            s.vplCount = vpls;
                                            s.rsmSize = rsmSize;
                                            s.indirectClamp = clamp;
                                            s.tiled = tiled;
                                            s.interleave = interleave;
                                            s.nearFieldRays = nearField;
                                        }
                                        if (shadowed) s.vplShadowMapSize = smSize;
                                        if (pooled) {
                                            if (unpooled >= vpls) continue;
                                            s.unpooledVpls = unpooled;
                                            s.poolMinRemoved = minRemoved;
                                            s.poolMaxAdded = maxAdded;
                                        }
                                        std::string label = toString(mode);
                                        if (indirect) label += " vpls=" + std::to_string(s.vplCount);
                                        if (pooled)
                                            label += " unpooled=" + std::to_string(s.unpooledVpls) +
                                                     " L=" + std::to_string(s.poolMinRemoved) +
                                                     " U=" + std::to_string(s.poolMaxAdded);
                                        if (shadowed) label += " sm=" + std::to_string(s.vplShadowMapSize);
                                        if (indirect)
                                            label += " rsm=" + std::to_string(s.rsmSize) + " clamp=" +
                                                     number(s.indirectClamp) + (s.tiled ? " tiled" : " per-pixel") +
                                                     (s.interleave > 1 ? " k=" + std::to_string(s.interleave) : "") +
                                                     (s.nearFieldRays > 0 ? " nf=" + std::to_string(s.nearFieldRays) : "");
                                        if (!spec.environmentLights.empty()) label += " env=" + std::to_string(envLights);
                                        if (seen.insert(label).second) out.push_back({s, label});
                                    }
    }
    return out;
}

std::vector<bool> paretoFront(const std::vector<SweepPoint>& points) {
    std::vector<bool> front(points.size(), false);
    for (std::size_t i = 0; i < points.size(); ++i) {
        const SweepPoint& p = points[i];
        if (!std::isfinite(p.timeMs) || !std::isfinite(p.error)) continue;
        bool dominated = false;
        for (std::size_t j = 0; j < points.size() && !dominated; ++j) {
            const SweepPoint& q = points[j];
            if (j == i || !std::isfinite(q.timeMs) || !std::isfinite(q.error)) continue;
            dominated = q.timeMs <= p.timeMs && q.error <= p.error && (q.timeMs < p.timeMs || q.error < p.error);
        }
        front[i] = !dominated;
    }
    return front;
}

}  // namespace vpl
