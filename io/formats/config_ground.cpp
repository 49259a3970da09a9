#include "io/formats/config_ground.h"

namespace vpl {

GroundSpec parseGround(const yaml::Reader& r, const yaml::Val& v) {
    using yaml::Val;
    GroundSpec g;
    g.where = v.where;
    if (v.node.IsScalar()) {
        if (r.string(v) == "shadow_catcher") {
            g.present = g.shadowCatcher = true;
            return g;
        }
        g.present = r.boolean(v);
        return g;
    }
    if (!v.node.IsMap())
        r.fail(v, "expected true, false, shadow_catcher, or a map of height, radius, color and shadow_catcher, got " +
                      yaml::describe(v.node));
    g.present = true;
    const yaml::Fields f = r.fields(v, {"height", "radius", "color", "shadow_catcher"});
    if (const Val* p = f.get("height")) g.height = r.floatIn(*p, -kMaxCoordinate, kMaxCoordinate);
    if (const Val* p = f.get("radius")) g.radius = r.floatIn(*p, 0.0, kMaxCoordinate, true);
    if (const Val* p = f.get("color")) {
        g.color = r.nonNegativeVec3(*p);
        if (g.color.x > 1.f || g.color.y > 1.f || g.color.z > 1.f) r.fail(*p, "an albedo: each of r, g, b within 0..1");
    }
    if (const Val* p = f.get("shadow_catcher")) g.shadowCatcher = r.boolean(*p);
    return g;
}

}  // namespace vpl
