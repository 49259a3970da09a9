#include "pipeline/mikktspace.h"

#include "pipeline/geometry.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <map>
#include <unordered_map>

namespace vpl {

namespace {

constexpr std::uint32_t kNone = 0xffffffffu;

// The reference's tests for zero: anything at or below the smallest normal float.
bool notZero(float x) { return std::abs(x) > FLT_MIN; }
bool notZero(const glm::vec3& v) { return notZero(v.x) || notZero(v.y) || notZero(v.z); }

glm::vec3 normalizedIfNotZero(const glm::vec3& v) { return notZero(v) ? v / glm::length(v) : v; }

// v's part in the plane perpendicular to unit n, normalised where not zero.
glm::vec3 inPlane(const glm::vec3& v, const glm::vec3& n) { return normalizedIfNotZero(v - glm::dot(n, v) * n); }

// The key that welds vertices: position, normal and UV compared as the reference compares them
// (float equality: -0 is 0).
struct VertexKey {
    float f[8];
    bool operator==(const VertexKey& o) const {
        for (int i = 0; i < 8; ++i)
            if (!(f[i] == o.f[i])) return false;
        return true;
    }
};
struct VertexKeyHash {
    std::size_t operator()(const VertexKey& k) const {
        std::size_t h = 1469598103934665603ull;
        for (float x : k.f) {
            if (x == 0.f) x = 0.f;  // one hash for -0 and +0
            std::uint32_t bits;
            std::memcpy(&bits, &x, 4);
            h = (h ^ bits) * 1099511628211ull;
        }
        return h;
    }
};

struct Triangle {
    std::uint32_t corner = 0;  // its first corner in the input's index list
    std::uint32_t v[3] = {};   // welded vertices
    glm::vec3 os{0.f}, ot{0.f};  // dP/du and dP/dv directions, signed by the UV orientation
    bool orientPreserving = false;
    bool groupWithAny = true;  // zero UV area or derivatives: takes the first group that reaches it
    int neighbor[3] = {-1, -1, -1};  // across the edge from corner i to corner i + 1
    int group[3] = {-1, -1, -1};
};

struct Group {
    std::uint32_t vertex;
    bool orientPreserving;
    std::vector<int> faces;
};

struct Frame {
    glm::vec3 os{1.f, 0.f, 0.f};  // the reference's default where nothing reaches a corner
    bool orientPreserving = false;
};

class Generator {
public:
    Generator(const std::vector<glm::vec3>& positions, const std::vector<glm::vec3>& normals,
              const std::vector<glm::vec2>& uvs, const std::vector<std::uint32_t>& indices)
        : positions_(positions), normals_(normals), uvs_(uvs), indices_(indices) {}

    // The frame of every corner of the input's index list.
    std::vector<Frame> corners() {
        weld();
        std::vector<std::uint32_t> degenerate;
        for (std::uint32_t c = 0; c + 2 < indices_.size(); c += 3) {
            if (indices_[c] >= n() || indices_[c + 1] >= n() || indices_[c + 2] >= n()) continue;
            Triangle t;
            t.corner = c;
            for (int i = 0; i < 3; ++i) t.v[i] = welded_[indices_[c + std::uint32_t(i)]];
            const glm::vec3 &p0 = positions_[t.v[0]], &p1 = positions_[t.v[1]], &p2 = positions_[t.v[2]];
            if (p0 == p1 || p0 == p2 || p1 == p2) degenerate.push_back(c);
            else triangles_.push_back(t);
        }
        for (Triangle& t : triangles_) derivatives(t);
        neighbors();
        buildGroups();
        std::vector<Frame> out(indices_.size());
        frames(out);
        // A degenerate triangle's corner takes the frame of the first good corner at its vertex.
        std::unordered_map<std::uint32_t, std::uint32_t> firstCorner;
        for (const Triangle& t : triangles_)
            for (std::uint32_t i = 0; i < 3; ++i) firstCorner.emplace(t.v[i], t.corner + i);
        for (std::uint32_t c : degenerate)
            for (std::uint32_t i = 0; i < 3; ++i)
                if (const auto it = firstCorner.find(welded_[indices_[c + i]]); it != firstCorner.end())
                    out[c + i] = out[it->second];
        return out;
    }

private:
    std::size_t n() const { return positions_.size(); }
    glm::vec2 uv(std::uint32_t v) const { return v < uvs_.size() ? uvs_[v] : glm::vec2(0.f); }

    void weld() {
        welded_.resize(n());
        std::unordered_map<VertexKey, std::uint32_t, VertexKeyHash> first;
        first.reserve(n());
        for (std::uint32_t v = 0; v < n(); ++v) {
            const glm::vec3 &p = positions_[v], &nv = normals_[v];
            const glm::vec2 t = uv(v);
            const VertexKey key{{p.x, p.y, p.z, nv.x, nv.y, nv.z, t.x, t.y}};
            welded_[v] = first.emplace(key, v).first->second;
        }
    }

    void derivatives(Triangle& t) const {
        const glm::vec3 &v1 = positions_[t.v[0]], &v2 = positions_[t.v[1]], &v3 = positions_[t.v[2]];
        const glm::vec2 t1 = uv(t.v[0]), t2 = uv(t.v[1]), t3 = uv(t.v[2]);
        const float t21x = t2.x - t1.x, t21y = t2.y - t1.y, t31x = t3.x - t1.x, t31y = t3.y - t1.y;
        const glm::vec3 d1 = v2 - v1, d2 = v3 - v1;
        const float signedAreaX2 = t21x * t31y - t21y * t31x;
        const glm::vec3 os = t31y * d1 - t21y * d2;
        const glm::vec3 ot = -t31x * d1 + t21x * d2;
        t.orientPreserving = signedAreaX2 > 0.f;
        if (!notZero(signedAreaX2)) return;
        const float area = std::abs(signedAreaX2), lenOs = glm::length(os), lenOt = glm::length(ot);
        const float sign = t.orientPreserving ? 1.f : -1.f;
        if (notZero(lenOs)) t.os = (sign / lenOs) * os;
        if (notZero(lenOt)) t.ot = (sign / lenOt) * ot;
        if (notZero(lenOs / area) && notZero(lenOt / area)) t.groupWithAny = false;
    }

    // Each edge's neighbour: a triangle with the same edge the other way round.
    void neighbors() {
        std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::pair<int, int>>> edges;
        for (int f = 0; f < int(triangles_.size()); ++f)
            for (int i = 0; i < 3; ++i)
                edges[{triangles_[std::size_t(f)].v[i], triangles_[std::size_t(f)].v[(i + 1) % 3]}].push_back({f, i});
        for (int f = 0; f < int(triangles_.size()); ++f)
            for (int i = 0; i < 3; ++i) {
                Triangle& t = triangles_[std::size_t(f)];
                if (t.neighbor[i] >= 0) continue;
                const auto it = edges.find({t.v[(i + 1) % 3], t.v[i]});
                if (it == edges.end()) continue;
                for (const auto& [g, j] : it->second) {
                    if (g == f || triangles_[std::size_t(g)].neighbor[j] >= 0) continue;
                    t.neighbor[i] = g;
                    triangles_[std::size_t(g)].neighbor[j] = f;
                    break;
                }
            }
    }

    static int cornerOf(const Triangle& t, std::uint32_t vertex) {
        for (int i = 0; i < 3; ++i)
            if (t.v[i] == vertex) return i;
        return -1;
    }

    // The faces around each vertex reached through shared edges with the same UV orientation.
    void buildGroups() {
        std::vector<int> stack;
        for (int f = 0; f < int(triangles_.size()); ++f)
            for (int i = 0; i < 3; ++i) {
                Triangle& seed = triangles_[std::size_t(f)];
                if (seed.groupWithAny || seed.group[i] >= 0) continue;
                const int g = int(groups_.size());
                groups_.push_back(Group{seed.v[i], seed.orientPreserving, {f}});
                seed.group[i] = g;
                // Depth first, the edge after the corner before the one before it, as the reference recurses.
                stack.clear();
                if (seed.neighbor[(i + 2) % 3] >= 0) stack.push_back(seed.neighbor[(i + 2) % 3]);
                if (seed.neighbor[i] >= 0) stack.push_back(seed.neighbor[i]);
                while (!stack.empty()) {
                    Triangle& t = triangles_[std::size_t(stack.back())];
                    const int face = stack.back();
                    stack.pop_back();
                    const int c = cornerOf(t, groups_[std::size_t(g)].vertex);
                    if (c < 0 || t.group[c] >= 0) continue;
                    // The first group to reach a group-with-anything triangle decides its orientation.
                    if (t.groupWithAny && t.group[0] < 0 && t.group[1] < 0 && t.group[2] < 0)
                        t.orientPreserving = groups_[std::size_t(g)].orientPreserving;
                    if (t.orientPreserving != groups_[std::size_t(g)].orientPreserving) continue;
                    groups_[std::size_t(g)].faces.push_back(face);
                    t.group[c] = g;
                    if (t.neighbor[(c + 2) % 3] >= 0) stack.push_back(t.neighbor[(c + 2) % 3]);
                    if (t.neighbor[c] >= 0) stack.push_back(t.neighbor[c]);
                }
            }
    }

    // The frame of `faces` at `vertex`: their derivatives in the vertex normal's
    // plane, weighted by each face's angle there (group-with-anything faces add nothing).
    glm::vec3 evalFrame(const std::vector<int>& faces, std::uint32_t vertex) const {
        glm::vec3 os(0.f);
        const glm::vec3 n = normals_[vertex];
        for (int f : faces) {
            const Triangle& t = triangles_[std::size_t(f)];
            if (t.groupWithAny) continue;
            const int i = cornerOf(t, vertex);
            if (i < 0) continue;
            const glm::vec3 p0 = positions_[t.v[(i + 2) % 3]], p1 = positions_[t.v[i]], p2 = positions_[t.v[(i + 1) % 3]];
            const glm::vec3 e1 = inPlane(p0 - p1, n), e2 = inPlane(p2 - p1, n);
            const float angle = std::acos(std::clamp(glm::dot(e1, e2), -1.f, 1.f));
            os += angle * inPlane(t.os, n);
        }
        return normalizedIfNotZero(os);
    }

    // Each group split where its faces' frames disagree (by more than 180
    // degrees: the default threshold keeps a group whole unless two frames are
    // exactly opposite), each part's frame given to its corners.
    void frames(std::vector<Frame>& out) const {
        constexpr float kThresholdCos = -1.f;  // cos(180 degrees)
        for (std::size_t g = 0; g < groups_.size(); ++g) {
            const Group& group = groups_[g];
            const glm::vec3 n = normals_[group.vertex];
            std::vector<std::pair<std::vector<int>, glm::vec3>> parts;
            for (int f : group.faces) {
                const Triangle& t = triangles_[std::size_t(f)];
                const glm::vec3 os = inPlane(t.os, n), ot = inPlane(t.ot, n);
                std::vector<int> members;
                for (int other : group.faces) {
                    const Triangle& u = triangles_[std::size_t(other)];
                    const bool any = t.groupWithAny || u.groupWithAny;
                    if (any || other == f ||
                        (glm::dot(os, inPlane(u.os, n)) > kThresholdCos && glm::dot(ot, inPlane(u.ot, n)) > kThresholdCos))
                        members.push_back(other);
                }
                std::sort(members.begin(), members.end());
                auto part = std::find_if(parts.begin(), parts.end(), [&](const auto& p) { return p.first == members; });
                if (part == parts.end()) {
                    const glm::vec3 frame = evalFrame(members, group.vertex);
                    parts.emplace_back(std::move(members), frame);
                    part = parts.end() - 1;
                }
                for (std::uint32_t i = 0; i < 3; ++i)
                    if (t.group[i] == int(g)) out[t.corner + i] = Frame{part->second, group.orientPreserving};
            }
        }
    }

    const std::vector<glm::vec3>& positions_;
    const std::vector<glm::vec3>& normals_;
    const std::vector<glm::vec2>& uvs_;
    const std::vector<std::uint32_t>& indices_;
    std::vector<std::uint32_t> welded_;  // each vertex's first vertex with its position, normal and UV
    std::vector<Triangle> triangles_;    // the good ones, in the input's order
    std::vector<Group> groups_;
};

}  // namespace

MikkTSpaceResult mikkTSpaceTangents(const std::vector<glm::vec3>& positions, const std::vector<glm::vec3>& normals,
                                    const std::vector<glm::vec2>& uvs,
                                    const std::vector<std::uint32_t>& triangleIndices) {
    const std::size_t n = positions.size();
    std::vector<glm::vec3> unitNormals(n, kFallbackNormal);
    for (std::size_t v = 0; v < n && v < normals.size(); ++v) unitNormals[v] = normals[v];
    const std::vector<Frame> corners = Generator(positions, unitNormals, uvs, triangleIndices).corners();

    MikkTSpaceResult out;
    out.indices = triangleIndices;
    out.sourceVertex.resize(n);
    for (std::uint32_t v = 0; v < n; ++v) out.sourceVertex[v] = v;
    out.tangents.assign(n, glm::vec4(0.f));
    std::vector<char> set(n, 0);
    std::unordered_map<std::uint32_t, std::vector<std::uint32_t>> copies;  // vertex -> its splits
    // glTF's handedness is the reference's sign negated (its bitangent points to increasing v).
    const auto tangentOf = [&](const Frame& f, std::uint32_t v) {
        return orthonormalizeTangent(unitNormals[v], glm::vec4(f.os, f.orientPreserving ? -1.f : 1.f));
    };
    for (std::size_t c = 0; c < out.indices.size(); ++c) {
        const std::uint32_t v = triangleIndices[c];
        if (v >= n) continue;
        const glm::vec4 t = tangentOf(corners[c], v);
        if (!set[v]) {
            out.tangents[v] = t;
            set[v] = 1;
            continue;
        }
        if (out.tangents[v] == t) continue;
        std::uint32_t into = kNone;
        for (std::uint32_t copy : copies[v])
            if (out.tangents[copy] == t) into = copy;
        if (into == kNone) {
            into = std::uint32_t(out.tangents.size());
            out.tangents.push_back(t);
            out.sourceVertex.push_back(v);
            copies[v].push_back(into);
        }
        out.indices[c] = into;
    }
    for (std::uint32_t v = 0; v < n; ++v)
        if (!set[v]) out.tangents[v] = tangentOf(Frame{}, v);
    return out;
}

}  // namespace vpl
