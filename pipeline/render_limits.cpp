#include "pipeline/render_limits.h"

#include <algorithm>
#include <cstdio>
#include <string>

namespace vpl {

namespace {

// A config's place carries the key's dotted path ("render.vpls"), which goes
// first in the message, as the YAML reader writes it; an option's place is its name.
[[noreturn]] void refuse(const SourceLoc& at, const std::string& message) {
    SourceLoc where = at;
    std::string prefix;
    if (!where.jsonPath.empty()) prefix = where.jsonPath + ": ";
    where.jsonPath.clear();
    throw InputError(where, prefix + message);
}

std::string gib(std::uint64_t bytes) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1f GiB", double(bytes) / double(std::uint64_t(1) << 30));
    return buf;
}

}  // namespace

void checkVplCounts(const RenderSettings& s) {
    const SourceLoc& vplsAt = s.vplCountWhere;
    const SourceLoc& unpooledAt = s.unpooledVplsWhere;
    if (s.vplCount < kMinVpls || s.vplCount > kMaxVpls)
        refuse(vplsAt, "must be in " + std::to_string(kMinVpls) + ".." + std::to_string(kMaxVpls) + ", got " +
                                     std::to_string(s.vplCount));
    if (s.unpooledVpls < 0 || s.unpooledVpls > kMaxUnpooledVpls)
        refuse(unpooledAt, "must be in 0.." + std::to_string(kMaxUnpooledVpls) + ", got " +
                                         std::to_string(s.unpooledVpls));
    if (s.unpooledVplsSet && s.unpooledVpls >= s.vplCount)
        refuse(unpooledAt, "must be below vpls (" + std::to_string(s.vplCount) +
                                         ") so the pool holds at least one VPL");
    if (s.mode == RenderMode::Pooled && s.unpooledVpls >= s.vplCount)
        refuse(vplsAt, std::to_string(s.vplCount) + " VPLs leave the pool no room in pooled mode: "
                                 "unpooled_vpls is " + std::to_string(s.unpooledVpls) +
                                 " (the default); set render.unpooled_vpls below vpls, or vpls above " +
                                 std::to_string(s.unpooledVpls));
}

int vplShadowLayers(const RenderSettings& s) {
    switch (s.mode) {
        case RenderMode::Pooled: return std::max(0, s.poolCapacity());
        case RenderMode::AllSm: return s.vplCount;
        default: return 0;
    }
}

std::uint64_t environmentMapsBytes(const Config& cfg) {
    if (!cfg.environment.present) return 0;
    const RenderSettings& s = cfg.render;
    const std::uint64_t shadow = std::uint64_t(s.shadowMapSize) * std::uint64_t(s.shadowMapSize) * kShadowMapBytesPerTexel;
    const std::uint64_t rsm = s.mode == RenderMode::Direct
                                  ? 0
                                  : std::uint64_t(s.rsmSize) * std::uint64_t(s.rsmSize) * kRsmBytesPerTexel;
    return std::uint64_t(s.environmentLightsFor(false)) * (shadow + rsm);
}

void checkRenderFits(const Config& cfg, const DeviceLimits& lim) {
    const SourceLoc& resAt = cfg.resolutionWhere;
    const std::string res = std::to_string(cfg.width) + "x" + std::to_string(cfg.height);
    struct Side {
        int limit;
        const char* name;
    };
    for (const Side& side : {Side{lim.maxTextureSize, "GL_MAX_TEXTURE_SIZE"},
                             Side{lim.maxRenderbufferSize, "GL_MAX_RENDERBUFFER_SIZE"}}) {
        if (side.limit > 0 && std::max(cfg.width, cfg.height) > side.limit)
            refuse(resAt, res + " is larger than this GL device allows: " + side.name + " is " +
                                        std::to_string(side.limit) + " pixels per side");
    }
    if ((lim.maxViewportWidth > 0 && cfg.width > lim.maxViewportWidth) ||
        (lim.maxViewportHeight > 0 && cfg.height > lim.maxViewportHeight))
        refuse(resAt, res + " is larger than this GL device allows: GL_MAX_VIEWPORT_DIMS is " +
                                    std::to_string(lim.maxViewportWidth) + "x" + std::to_string(lim.maxViewportHeight));
    const std::uint64_t frameBytes = std::uint64_t(cfg.width) * std::uint64_t(cfg.height) * kFrameBytesPerPixel;
    if (frameBytes > kFrameBudgetBytes)
        refuse(resAt, res + " needs " + gib(frameBytes) + " for the frame's buffers (" +
                                    std::to_string(kFrameBytesPerPixel) + " bytes per pixel), more than the budget of " +
                                    gib(kFrameBudgetBytes) + " (at most " +
                                    std::to_string(kFrameBudgetBytes / kFrameBytesPerPixel) + " pixels)");

    const RenderSettings& s = cfg.render;
    const int layers = vplShadowLayers(s);
    if (lim.maxArrayTextureLayers > 0 && layers > lim.maxArrayTextureLayers) {
        const SourceLoc& vplsAt = s.vplCountWhere;
        const std::string limit = std::to_string(lim.maxArrayTextureLayers);
        if (s.mode == RenderMode::AllSm)
            refuse(vplsAt, std::to_string(s.vplCount) + " VPLs in allsm mode need a shadow-map layer each, and "
                                     "this GL device allows " + limit + " (GL_MAX_ARRAY_TEXTURE_LAYERS): at most " +
                                     limit + " VPLs in allsm mode");
        refuse(vplsAt, std::to_string(s.vplCount) + " VPLs in pooled mode keep a pool of " +
                                     std::to_string(layers) + " (vpls - unpooled_vpls " + std::to_string(s.unpooledVpls) +
                                     ") with a shadow-map layer each, and this GL device allows " + limit +
                                     " (GL_MAX_ARRAY_TEXTURE_LAYERS): at most " + limit + " pooled VPLs");
    }
    const std::uint64_t envBytes = environmentMapsBytes(cfg);
    if (envBytes > kEnvironmentMapsBudgetBytes) {
        const std::uint64_t perLight = envBytes / std::uint64_t(s.environmentLightsFor(false));
        refuse(cfg.environment.where,
               std::to_string(s.environmentLightsFor(false)) + " environment lights (render.environment_lights) with "
               "shadow_map_size " + std::to_string(s.shadowMapSize) +
                   (s.mode == RenderMode::Direct ? "" : " and rsm_size " + std::to_string(s.rsmSize)) + " need " +
                   gib(envBytes) + " for their shadow maps" + (s.mode == RenderMode::Direct ? "" : " and RSMs") +
                   ", more than the budget of " + gib(kEnvironmentMapsBudgetBytes) + ": at most " +
                   std::to_string(kEnvironmentMapsBudgetBytes / perLight) + " lights at these sizes");
    }
}

}  // namespace vpl
