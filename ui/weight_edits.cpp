#include "ui/weight_edits.h"

#include <QFile>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QSaveFile>

#include "core/error.h"

namespace rt::ui {

std::shared_ptr<const Character> withWeightEdits(const Character& rig, const WeldedSurface& welded, const WeightEdits& edits) {
    auto out = std::make_shared<Character>(rig);
    for (size_t m = 0; m < out->meshes.size() && m < welded.meshOffset.size(); ++m) {
        Mesh& mesh = out->meshes[m];
        if (mesh.skin.weights.size() != static_cast<size_t>(mesh.vertexCount())) continue;
        for (int v = 0; v < mesh.vertexCount(); ++v) {
            const auto it = edits.find(welded.welded(static_cast<int>(m), v));
            if (it != edits.end()) mesh.skin.weights[v] = it->second;
        }
    }
    return out;
}

QString weightEditsPath(const QString& projectPath) { return projectPath + ".weights.json"; }

void saveWeightEdits(const QString& path, const WeightEdits& edits, const Skeleton& skeleton) {
    if (edits.empty()) {
        QFile::remove(path);
        return;
    }
    QJsonArray vertices;
    for (const auto& [v, list] : edits) {
        QJsonArray weights;
        for (const Influence& i : list)
            if (i.joint >= 0 && i.joint < skeleton.jointCount())
                weights.append(QJsonArray{QString::fromStdString(skeleton.joints[i.joint].name), i.weight});
        vertices.append(QJsonObject{{"vertex", v}, {"weights", weights}});
    }
    const QJsonObject root{{"format", "rigtransfer-weight-edits"}, {"version", 1}, {"vertices", vertices}};
    QSaveFile f(path);  // written aside, then renamed
    if (!f.open(QIODevice::WriteOnly) || f.write(QJsonDocument(root).toJson(QJsonDocument::Compact)) < 0 || !f.commit())
        throw InputError(path.toStdString(), "cannot be written: " + f.errorString().toStdString());
}

WeightEdits loadWeightEdits(const QString& path, const Skeleton& skeleton) {
    WeightEdits edits;
    QFile f(path);
    if (!f.exists()) return edits;
    if (f.size() > (256 << 20) || !f.open(QIODevice::ReadOnly)) throw InputError(path.toStdString(), "cannot be read");
    QJsonParseError error;
    const QJsonDocument doc = QJsonDocument::fromJson(f.readAll(), &error);
    const QJsonObject root = doc.object();
    if (error.error != QJsonParseError::NoError || root.value("format").toString() != "rigtransfer-weight-edits")
        throw InputError(path.toStdString(), "is not a RigTransfer weight edit file");
    for (const QJsonValue& x : root.value("vertices").toArray()) {
        const int v = x.toObject().value("vertex").toInt(-1);
        if (v < 0) continue;
        std::vector<Influence> list;
        for (const QJsonValue& w : x.toObject().value("weights").toArray()) {
            const int j = skeleton.find(w.toArray().at(0).toString().toStdString());
            const double weight = w.toArray().at(1).toDouble(-1);
            if (j >= 0 && weight >= 0 && weight <= 1) list.push_back({j, weight});
        }
        edits[v] = list;
    }
    return edits;
}

}  // namespace rt::ui
