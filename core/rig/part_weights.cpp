#include "core/rig/part_weights.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <set>

#include "core/mesh/tri_mesh.h"
#include "core/rig/weight_touchup.h"

namespace rt {

namespace {

/// One original copy of a source position: its mesh, its vertex there, its welded vertex.
struct Copy {
    int mesh, vertex, welded;
};

/// The source's copies: per position cluster (WeldedSurface::clusterOf: welded vertices kept apart as parts
/// share one), the first copy of each (mesh, welded vertex).
struct SourceCopies {
    std::vector<std::vector<Copy>> copies;
    std::vector<char> differs;  ///< copies with different weights
    std::vector<int> clusterOf;  ///< welded vertex → cluster
    bool any = false;

    const std::vector<Copy>& of(int welded) const { return copies[clusterOf[welded]]; }
    bool differsAt(int welded) const { return differs[clusterOf[welded]] != 0; }
};

SourceCopies sourceCopies(const Character& source, const WeldedSurface& surface) {
    SourceCopies out;
    const int n = surface.mesh.vertexCount();
    out.clusterOf = surface.clusterOf;
    if (out.clusterOf.size() != static_cast<size_t>(n)) {
        out.clusterOf.resize(n);
        std::iota(out.clusterOf.begin(), out.clusterOf.end(), 0);
    }
    const int clusters = n ? *std::max_element(out.clusterOf.begin(), out.clusterOf.end()) + 1 : 0;
    out.copies.resize(clusters);
    out.differs.assign(clusters, 0);
    for (size_t m = 0; m < source.meshes.size(); ++m) {
        const Mesh& mesh = source.meshes[m];
        if (mesh.skin.isEmpty()) continue;
        for (int v = 0; v < mesh.vertexCount(); ++v) {
            const int w = surface.welded(static_cast<int>(m), v);
            if (w < 0) continue;
            const int c = out.clusterOf[w];
            auto& list = out.copies[c];
            if (std::any_of(list.begin(), list.end(), [&](const Copy& x) { return x.mesh == static_cast<int>(m) && x.welded == w; }))
                continue;
            if (!list.empty()) {
                const auto& first = source.meshes[list.front().mesh].skin.weights[list.front().vertex];
                if (weightDistance(first, mesh.skin.weights[v]) > 1e-9) out.differs[c] = 1, out.any = true;
            }
            list.push_back({static_cast<int>(m), v, w});
        }
    }
    return out;
}

/// The one source mesh holding all three corners of welded face f (-1: none or several).
int meshOfFace(const SourceCopies& c, const TriMesh& mesh, int f) {
    int found = -1;
    for (const Copy& first : c.of(mesh.F(f, 0))) {
        const int m = first.mesh;
        if (m == found) continue;  // another copy of the same mesh at this corner
        bool all = true;
        for (int k = 1; k < 3 && all; ++k) {
            const auto& list = c.of(mesh.F(f, k));
            all = std::any_of(list.begin(), list.end(), [&](const Copy& x) { return x.mesh == m; });
        }
        if (!all) continue;
        if (found >= 0) return -1;
        found = m;
    }
    return found;
}

/// `mesh`'s weights restricted to the joints that weigh on `piece` (renormalised). A vertex with none of them
/// (a piece cut above the source's seam: its top band matched on the other piece) takes its neighbours' weights
/// from the vertices that kept some (fillAcrossCopies; `weldedOf` as there). Returns the number of vertices changed.
int keepJointsOf(const Mesh& piece, Mesh& mesh, const std::vector<int>& weldedOf, int maxInfluences) {
    std::set<int> joints;
    for (const auto& list : piece.skin.weights)
        for (const Influence& inf : list)
            if (inf.weight > 0) joints.insert(inf.joint);
    int changed = 0;
    std::vector<char> none(mesh.skin.weights.size(), 0);
    for (size_t v = 0; v < mesh.skin.weights.size(); ++v) {
        auto& list = mesh.skin.weights[v];
        Skin one;
        one.weights.resize(1);
        double kept = 0, all = 0;
        for (const Influence& inf : list) {
            all += inf.weight;
            if (joints.count(inf.joint)) one.weights[0].push_back(inf), kept += inf.weight;
        }
        none[v] = all > 0 && !(kept > 0);
        if (!(kept > 0) || kept >= all) continue;
        for (Influence& inf : one.weights[0]) inf.weight /= kept;
        one.limitInfluences(maxInfluences);
        list = one.weights[0];
        ++changed;
    }
    if (std::find(none.begin(), none.end(), 1) == none.end()) return changed;
    return changed + fillAcrossCopies(mesh, weldedOf, none, maxInfluences);
}

}  // namespace

int fillAcrossCopies(Mesh& mesh, const std::vector<int>& weldedOf, const std::vector<char>& none, int maxInfluences) {
    const int n = mesh.vertexCount();
    std::vector<int> rep(n);
    std::map<int, int> first;
    for (int v = 0; v < n; ++v) rep[v] = weldedOf[v] < 0 ? v : first.emplace(weldedOf[v], v).first->second;
    TriMesh welded{mesh.V, mesh.F};  // each face on the first copy of each corner
    for (int f = 0; f < welded.faceCount(); ++f)
        for (int k = 0; k < 3; ++k) welded.F(f, k) = rep[welded.F(f, k)];
    const std::vector<std::vector<int>> neighbours = vertexAdjacency(welded);
    std::vector<char> unsettled(n, 0);
    for (int v = 0; v < n; ++v)
        if (none[v]) unsettled[rep[v]] = 1;
    const VertexWeights before = mesh.skin.weights;
    VertexWeights W = before;
    fillFromOutside(W, neighbours, unsettled);
    int filled = 0;
    for (int v = 0; v < n; ++v) {
        const int r = rep[v];
        // Not reached (unchanged), or reached only from vertices with no weights at all: v keeps its own.
        if (!unsettled[r] || W[r].empty() || weightDistance(W[r], before[r]) <= 0) continue;
        Skin one;
        one.weights = {W[r]};
        one.limitInfluences(maxInfluences);
        mesh.skin.weights[v] = one.weights[0];
        ++filled;
    }
    return filled;
}

int readOwnPartWeights(Character& target, const WeldedSurface& targetSurface, const Character& source,
                       const WeldedSurface& sourceSurface, const CorrespondenceResult& corr,
                       const std::vector<double>& reliability, int maxInfluences) {
    const SourceCopies copies = sourceCopies(source, sourceSurface);
    if (!copies.any || corr.targetToSource.size() != static_cast<size_t>(targetSurface.mesh.vertexCount())) return 0;
    const TriMesh& sm = sourceSurface.mesh;
    const auto matchOf = [&](int m, int v) -> const SurfacePoint* {
        const int t = targetSurface.welded(m, v);
        if (t < 0 || !corr.targetToSource[t].isValid()) return nullptr;
        return &corr.targetToSource[t];
    };
    int changed = 0;
    for (size_t mt = 0; mt < target.meshes.size(); ++mt) {
        Mesh& mesh = target.meshes[mt];
        if (mesh.skin.weights.size() != static_cast<size_t>(mesh.vertexCount())) continue;
        // The source mesh this target mesh corresponds to: where most of its matches lie.
        std::map<int, int> votes;
        for (int v = 0; v < mesh.vertexCount(); ++v)
            if (const SurfacePoint* sp = matchOf(static_cast<int>(mt), v)) {
                const int s = meshOfFace(copies, sm, sp->face);
                if (s >= 0) ++votes[s];
            }
        int own = -1, best = 0, total = 0;
        for (const auto& [s, n] : votes) {
            total += n;
            if (n > best) best = n, own = s;
        }
        if (own < 0) continue;
        for (int v = 0; v < mesh.vertexCount(); ++v) {
            const SurfacePoint* sp = matchOf(static_cast<int>(mt), v);
            const int t = targetSurface.welded(static_cast<int>(mt), v);
            if (!sp || !(reliability[t] > 0)) continue;
            bool seam = false;
            for (int k = 0; k < 3; ++k) seam = seam || copies.differsAt(sm.F(sp->face, k));
            if (!seam) continue;
            std::map<int, double> acc;
            for (int k = 0; k < 3; ++k) {
                const int corner = sm.F(sp->face, k);
                const auto& list = copies.of(corner);
                if (list.empty()) continue;
                // The corner's own copy in the target mesh's source mesh, else that mesh's copy kept apart at the
                // same position, else the corner's own copy in another mesh.
                const auto find = [&](auto&& wanted) { return std::find_if(list.begin(), list.end(), wanted); };
                auto it = find([&](const Copy& c) { return c.mesh == own && c.welded == corner; });
                if (it == list.end()) it = find([&](const Copy& c) { return c.mesh == own; });
                if (it == list.end()) it = find([&](const Copy& c) { return c.welded == corner; });
                const Copy& copy = it != list.end() ? *it : list.front();
                for (const Influence& inf : source.meshes[copy.mesh].skin.weights[copy.vertex])
                    acc[inf.joint] += sp->bary[k] * inf.weight;
            }
            Skin one;
            one.weights.resize(1);
            for (const auto& [j, w] : acc)
                if (w > 0) one.weights[0].push_back({j, w});
            if (one.weights[0].empty()) continue;
            one.limitInfluences(maxInfluences);
            mesh.skin.weights[v] = one.weights[0];
            ++changed;
        }
        // A target mesh that is a piece of its own (nearly all its matches on one source mesh) moves with that
        // source mesh's joints only: a match across the seam (the pieces of two characters are cut at other
        // places) does not bring in the other piece's joints.
        if (best >= kOwnMeshShare * total) {
            std::vector<int> weldedOf(mesh.vertexCount());
            for (int v = 0; v < mesh.vertexCount(); ++v) weldedOf[v] = targetSurface.welded(static_cast<int>(mt), v);
            changed += keepJointsOf(source.meshes[own], mesh, weldedOf, maxInfluences);
        }
    }
    return changed;
}

}  // namespace rt
