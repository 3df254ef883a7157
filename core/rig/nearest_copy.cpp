#include "core/rig/nearest_copy.h"

#include <limits>

#include "core/correspondence/correspondence.h"
#include "core/error.h"
#include "core/mesh/character_transform.h"
#include "core/rig/skin_transfer.h"

namespace rt {

NearestCopyResult nearestCopyTransfer(const Character& source, const Character& target, const MarkerSet& markers) {
    const std::string srcName = source.sourcePath.empty() ? "<source>" : source.sourcePath;
    const std::string dstName = target.sourcePath.empty() ? "<target>" : target.sourcePath;
    if (!source.isRigged()) throw InputError(srcName, "the source is not rigged (no skeleton or no skin weights)");
    if (target.vertexCount() == 0 || target.faceCount() == 0) throw InputError(dstName, "the target has no triangles");
    if (markers.size() < 3) throw InputError("<markers>", "at least 3 marker pairs are needed");
    const WeldedSurface src = weldSurface(source), dst = weldSurface(target);
    for (const MarkerPair& p : markers.pairs)
        if (p.source >= src.mesh.vertexCount() || p.target >= dst.mesh.vertexCount())
            throw InputError("<markers>", "a marker index lies outside the welded surfaces");

    NearestCopyResult out;
    out.alignment = markerSimilarity(src.mesh, dst.mesh, markers);
    const std::vector<std::vector<Influence>> srcWeights = weldedWeights(source, src);
    // The aligned source vertices; a plain scan per target vertex (the baseline is for comparisons on
    // test-set sizes, a few thousand vertices, where it takes milliseconds).
    Eigen::MatrixX3d aligned(src.mesh.vertexCount(), 3);
    const Eigen::Matrix3d A = out.alignment.block<3, 3>(0, 0);
    const Eigen::Vector3d t = out.alignment.block<3, 1>(0, 3);
    for (int v = 0; v < src.mesh.vertexCount(); ++v)
        aligned.row(v) = (A * src.mesh.V.row(v).transpose() + t).transpose();
    std::vector<std::vector<Influence>> weights(dst.mesh.vertexCount());
    for (int v = 0; v < dst.mesh.vertexCount(); ++v) {
        int best = -1;
        double bd = std::numeric_limits<double>::infinity();
        for (int s = 0; s < aligned.rows(); ++s) {
            if (srcWeights[s].empty()) continue;
            const double d = (aligned.row(s) - dst.mesh.V.row(v)).squaredNorm();
            if (d < bd) bd = d, best = s;
        }
        if (best < 0) continue;
        weights[v] = srcWeights[best];
        ++out.copiedVertices;
    }

    const Character moved = transformCharacter(source, out.alignment);
    out.character = riggedCopy(target, moved.skeleton, moved.animations);
    applyWeldedWeights(out.character, dst, weights);
    return out;
}

}  // namespace rt
