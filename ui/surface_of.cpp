#include "ui/surface_of.h"

#include <QDir>
#include <QFileInfo>

#include "ui/document.h"

namespace rt::ui {

namespace {

Eigen::MatrixX3d concatenated(const std::vector<Eigen::MatrixX3d>& parts) {
    Eigen::Index n = 0;
    for (const auto& p : parts) n += p.rows();
    Eigen::MatrixX3d V(n, 3);
    Eigen::Index o = 0;
    for (const auto& p : parts) {
        V.middleRows(o, p.rows()) = p;
        o += p.rows();
    }
    return V;
}

}  // namespace

ViewportSurface surfaceOf(const LoadedCharacter& lc) {
    const Character& c = lc.character;
    ViewportSurface s;
    std::vector<Eigen::MatrixX3d> parts;
    Eigen::Index nf = 0;
    bool allUV = true;
    for (const auto& m : c.meshes) {
        parts.push_back(m.V);
        nf += m.F.rows();
        allUV = allUV && m.UV.rows() == m.V.rows();
    }
    s.V = concatenated(parts);
    s.F.resize(nf, 3);
    if (allUV) s.UV.resize(s.V.rows(), 2);
    Eigen::Index vo = 0, fo = 0;
    for (const auto& m : c.meshes) {
        s.F.middleRows(fo, m.F.rows()) = m.F.array() + static_cast<int>(vo);
        if (allUV) s.UV.middleRows(vo, m.V.rows()) = m.UV;
        vo += m.V.rows();
        fo += m.F.rows();
    }
    for (const auto& m : c.meshes) {
        if (m.material < 0 || m.material >= static_cast<int>(c.materials.size())) continue;
        const std::string& tex = c.materials[m.material].baseColorTexture;
        if (tex.empty()) continue;
        const QDir dir = QFileInfo(QString::fromStdString(lc.path)).absoluteDir();
        s.texturePath = dir.absoluteFilePath(QString::fromStdString(tex));
        break;
    }
    s.weldedOf = lc.welded.weldedOf;
    s.weldedV = lc.welded.mesh.V;
    return s;
}

}  // namespace rt::ui
