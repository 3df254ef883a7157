#include "ui/commands/commands.h"

#include <QUndoCommand>

#include "ui/weight_edits.h"
#include <algorithm>
#include <cmath>
#include <limits>

namespace rt::ui::commands {

namespace {

enum MergeId { kNoMerge = -1, kMoveMarker = 1, kCandidateParams = 2, kCorrespondenceParams = 3, kExportSettings = 4, kTransferSettings = 5, kPlaceJoint = 6 };

class StateCommand : public QUndoCommand {
public:
    StateCommand(Document& doc, const QString& text, DocState after, int mergeId = kNoMerge, int mergeKey = 0)
        : QUndoCommand(text), m_doc(doc), m_before(doc.state()), m_after(std::move(after)), m_id(mergeId),
          m_key(mergeKey) {}
    void redo() override { m_doc.setState(m_after); }
    void undo() override { m_doc.setState(m_before); }
    int id() const override { return m_id; }
    bool mergeWith(const QUndoCommand* other) override {
        auto* o = static_cast<const StateCommand*>(other);
        if (o->m_id != m_id || o->m_key != m_key) return false;
        m_after = o->m_after;
        return true;
    }

private:
    Document& m_doc;
    DocState m_before, m_after;
    int m_id, m_key;
};

void push(Document& doc, const QString& text, DocState after, int mergeId = kNoMerge, int key = 0) {
    doc.undoStack()->push(new StateCommand(doc, text, std::move(after), mergeId, key));
}

void touch(Document& doc, DocState& s, Stage stage) { s.stamps.touched[static_cast<int>(stage)] = doc.nextSerial(); }

Eigen::Vector3d weldedPos(const LoadedCharacter* c, int v) {
    if (!c || v < 0 || v >= c->welded.mesh.vertexCount()) return Eigen::Vector3d::Zero();
    return c->welded.mesh.V.row(v).transpose();
}

/// Colour keys and residuals travel with their pairs (DocState::markerKeys, markerResidual by row).
struct PairRows {
    DocState& s;
    bool keyed, residuals;
    explicit PairRows(DocState& state)
        : s(state), keyed(state.markerKeys.size() == state.project.markers.pairs.size()),
          residuals(state.project.markerResidual.size() == state.project.markers.pairs.size()) {
        if (!keyed) {  // a project just opened: the rows are the keys
            s.markerKeys.resize(s.project.markers.pairs.size());
            for (size_t i = 0; i < s.markerKeys.size(); ++i) s.markerKeys[i] = static_cast<int>(i);
            s.nextMarkerKey = std::max(s.nextMarkerKey, static_cast<int>(s.markerKeys.size()));
        }
    }
    std::vector<double>& residual() { return s.project.markerResidual; }
    void insert(int row) {
        s.markerKeys.insert(s.markerKeys.begin() + row, s.nextMarkerKey++);
        if (residuals) residual().insert(residual().begin() + row, std::numeric_limits<double>::quiet_NaN());
    }
    void erase(int row) {
        s.markerKeys.erase(s.markerKeys.begin() + row);
        if (residuals) residual().erase(residual().begin() + row);
    }
    void move(int from, int to) {
        auto shift = [&](auto& v) {
            const auto x = v[from];
            v.erase(v.begin() + from);
            v.insert(v.begin() + to, x);
        };
        shift(s.markerKeys);
        if (residuals) shift(residual());
    }
    void changed(int row) {  // an end moved: its residual no longer applies
        if (residuals) residual()[row] = std::numeric_limits<double>::quiet_NaN();
    }
};

/// Nearest welded vertex of `c` to `x` and its distance.
std::pair<int, double> nearestVertex(const LoadedCharacter& c, const Eigen::Vector3d& x) {
    const auto& V = c.welded.mesh.V;
    int best = -1;
    double d2 = std::numeric_limits<double>::infinity();
    for (Eigen::Index v = 0; v < V.rows(); ++v) {
        const double d = (V.row(v).transpose() - x).squaredNorm();
        if (d < d2) d2 = d, best = static_cast<int>(v);
    }
    return {best, std::sqrt(d2)};
}

/// Keeps the pairs whose position on `side` lies on the new surface (moved to its nearest vertex).
KeptMarkers keepFittingMarkers(DocState& s, int side, const LoadedCharacter* loaded) {
    KeptMarkers k;
    PairRows rows(s);
    auto& pairs = s.project.markers.pairs;
    const double tolerance = loaded ? 0.005 * boundingBoxDiagonal(loaded->welded.mesh.V) : 0.0;
    for (int i = static_cast<int>(pairs.size()) - 1; i >= 0; --i) {
        MarkerPair& p = pairs[i];
        const auto [v, d] = loaded ? nearestVertex(*loaded, side == 0 ? p.sourcePosition : p.targetPosition)
                                   : std::pair<int, double>{-1, 0.0};
        if (v >= 0 && d <= tolerance) {
            (side == 0 ? p.source : p.target) = v;
            (side == 0 ? p.sourcePosition : p.targetPosition) = loaded->welded.mesh.V.row(v).transpose();
            ++k.kept;
        } else {
            pairs.erase(pairs.begin() + i);
            rows.erase(i);
            ++k.dropped;
        }
    }
    return k;
}

}  // namespace

KeptMarkers setInput(Document& doc, int side, std::shared_ptr<const LoadedCharacter> loaded) {
    DocState s = doc.state();
    (side == 0 ? s.source : s.target) = loaded;
    (side == 0 ? s.project.sourcePath : s.project.targetPath) = loaded ? loaded->path : std::string();
    // Results index the old surface: they go (undo brings them back); markers stay where they still fit.
    const KeptMarkers kept = keepFittingMarkers(s, side, loaded.get());
    s.project.sourceCandidates = nullptr;
    s.project.targetCandidates = nullptr;
    s.project.setCorrespondence(nullptr);
    s.posedSource = nullptr;
    s.project.jointPlacements.clear();  // positions on the old target / joints of the old source
    s.transferred = nullptr;
    s.transferReliability = nullptr;
    if (side == 1) s.weightEdits.clear();  // vertices of the old target
    touch(doc, s, Stage::Load);
    const QString name = loaded ? QString::fromStdString(loaded->path).section('/', -1) : QString("none");
    push(doc, (side == 0 ? QObject::tr("Load source %1") : QObject::tr("Load target %1")).arg(name), std::move(s));
    return kept;
}

void addMarkerPair(Document& doc, const MarkerPair& pair, int row) {
    DocState s = doc.state();
    MarkerPair p = pair;
    p.sourcePosition = weldedPos(doc.source(), p.source);
    p.targetPosition = weldedPos(doc.target(), p.target);
    PairRows rows(s);
    auto& v = s.project.markers.pairs;
    if (row < 0 || row > static_cast<int>(v.size())) row = static_cast<int>(v.size());
    v.insert(v.begin() + row, p);
    rows.insert(row);
    touch(doc, s, Stage::Markers);
    push(doc, QObject::tr("Add marker pair %1 (%2 ↔ %3)").arg(row + 1).arg(p.source).arg(p.target), std::move(s));
}

void addMarkerPairs(Document& doc, const std::vector<MarkerPair>& pairs, const QString& text) {
    if (pairs.empty()) return;
    DocState s = doc.state();
    PairRows rows(s);
    auto& v = s.project.markers.pairs;
    for (MarkerPair p : pairs) {
        p.sourcePosition = weldedPos(doc.source(), p.source);
        p.targetPosition = weldedPos(doc.target(), p.target);
        v.push_back(p);
        rows.insert(static_cast<int>(v.size()) - 1);
    }
    touch(doc, s, Stage::Markers);
    push(doc, text, std::move(s));
}

int applySuggestedPairs(Document& doc, const std::vector<MarkerPair>& suggested) {
    DocState s = doc.state();
    PairRows rows(s);
    auto& v = s.project.markers.pairs;
    int replaced = 0;
    for (int r = static_cast<int>(v.size()) - 1; r >= 0; --r)
        if (v[r].suggested) v.erase(v.begin() + r), rows.erase(r), ++replaced;
    int added = 0;
    for (MarkerPair p : suggested) {
        bool used = false;
        for (const MarkerPair& q : v) used = used || q.source == p.source || q.target == p.target;
        if (used) continue;
        p.suggested = true;
        p.sourcePosition = weldedPos(doc.source(), p.source);
        p.targetPosition = weldedPos(doc.target(), p.target);
        v.push_back(p);
        rows.insert(static_cast<int>(v.size()) - 1);
        ++added;
    }
    if (added == 0 && replaced == 0) return 0;
    touch(doc, s, Stage::Markers);
    push(doc, QObject::tr("Suggest %1 marker pairs").arg(added), std::move(s));
    return added;
}

std::vector<int> suggestedRows(const Document& doc) {
    std::vector<int> rows;
    const auto& v = doc.project().markers.pairs;
    for (int r = 0; r < static_cast<int>(v.size()); ++r)
        if (v[r].suggested) rows.push_back(r);
    return rows;
}

int acceptMarkerPairs(Document& doc, std::vector<int> rows) {
    DocState s = doc.state();
    auto& v = s.project.markers.pairs;
    std::sort(rows.begin(), rows.end());
    rows.erase(std::unique(rows.begin(), rows.end()), rows.end());
    std::vector<int> accepted;
    for (int r : rows)
        if (r >= 0 && r < static_cast<int>(v.size()) && v[r].suggested) v[r].suggested = false, accepted.push_back(r);
    if (accepted.empty()) return 0;
    // Which pairs are used does not change: no result becomes stale.
    push(doc, accepted.size() == 1 ? QObject::tr("Accept suggested pair %1").arg(accepted.front() + 1)
                                   : QObject::tr("Accept %1 suggested pairs").arg(accepted.size()),
         std::move(s));
    return static_cast<int>(accepted.size());
}

void setMarkers(Document& doc, const MarkerSet& markers, const QString& text) {
    DocState s = doc.state();
    s.project.markers = markers;
    s.project.markerResidual.clear();  // residuals of other pairs
    s.markerKeys.clear();
    for (int i = 0; i < markers.size(); ++i) s.markerKeys.push_back(s.nextMarkerKey++);
    touch(doc, s, Stage::Markers);
    push(doc, text, std::move(s));
}

void removeMarkerPairs(Document& doc, std::vector<int> rows) {
    DocState s = doc.state();
    PairRows pr(s);
    auto& v = s.project.markers.pairs;
    std::sort(rows.begin(), rows.end());
    rows.erase(std::unique(rows.begin(), rows.end()), rows.end());
    int removed = 0;
    for (auto it = rows.rbegin(); it != rows.rend(); ++it)
        if (*it >= 0 && *it < static_cast<int>(v.size())) v.erase(v.begin() + *it), pr.erase(*it), ++removed;
    if (removed == 0) return;
    touch(doc, s, Stage::Markers);
    push(doc, removed == 1 ? QObject::tr("Remove marker pair %1").arg(rows.front() + 1)
                           : QObject::tr("Remove %1 marker pairs").arg(removed),
         std::move(s));
}

void moveMarker(Document& doc, int row, int side, int vertex) {
    DocState s = doc.state();
    PairRows pr(s);
    auto& v = s.project.markers.pairs;
    if (row < 0 || row >= static_cast<int>(v.size())) return;
    pr.changed(row);
    if (v[row].suggested) v[row].suggested = false, v[row].confidence = -1;  // placed by the user now
    if (side == 0) {
        if (v[row].source == vertex) return;
        v[row].source = vertex;
        v[row].sourcePosition = weldedPos(doc.source(), vertex);
    } else {
        if (v[row].target == vertex) return;
        v[row].target = vertex;
        v[row].targetPosition = weldedPos(doc.target(), vertex);
    }
    touch(doc, s, Stage::Markers);
    push(doc, QObject::tr("Move %1 marker of pair %2 to vertex %3").arg(side == 0 ? "source" : "target").arg(row + 1).arg(vertex),
         std::move(s), kMoveMarker, row * 2 + side);
}

void reorderMarkerPair(Document& doc, int from, int to) {
    DocState s = doc.state();
    PairRows pr(s);
    auto& v = s.project.markers.pairs;
    const int n = static_cast<int>(v.size());
    if (from < 0 || from >= n || to < 0 || to >= n || from == to) return;
    const MarkerPair p = v[from];
    v.erase(v.begin() + from);
    v.insert(v.begin() + to, p);
    pr.move(from, to);
    touch(doc, s, Stage::Markers);
    push(doc, QObject::tr("Move marker pair %1 to position %2").arg(from + 1).arg(to + 1), std::move(s));
}

void renameMarkerPair(Document& doc, int row, const std::string& name) {
    DocState s = doc.state();
    auto& v = s.project.markers.pairs;
    if (row < 0 || row >= static_cast<int>(v.size()) || v[row].name == name) return;
    v[row].name = name;  // a label only: no result becomes stale
    push(doc, QObject::tr("Name marker pair %1 \"%2\"").arg(row + 1).arg(QString::fromStdString(name)), std::move(s));
}

void setCandidateParams(Document& doc, const CandidateParams& p) {
    const auto& c = doc.project().candidateParams;
    if (c.count == p.count && c.geodesic == p.geodesic && c.seed == p.seed) return;
    DocState s = doc.state();
    s.project.candidateParams = p;
    touch(doc, s, Stage::Candidates);
    push(doc, QObject::tr("Candidate settings (k=%1, %2, seed %3)").arg(p.count).arg(p.geodesic ? "geodesic" : "Euclidean").arg(p.seed),
         std::move(s), kCandidateParams);
}

void setCorrespondenceParams(Document& doc, const CorrespondenceParams& p, const std::string& method) {
    const auto& c = doc.project().correspondenceParams;
    if (c.solver == p.solver && c.fairingRounds == p.fairingRounds && c.markerWeight == p.markerWeight &&
        doc.project().correspondenceMethod == method)
        return;
    DocState s = doc.state();
    s.project.correspondenceParams = p;
    s.project.correspondenceMethod = method;
    touch(doc, s, Stage::Correspondence);
    push(doc, QObject::tr("Correspondence settings (%1, %2, %3 rounds, weight %4)")
                  .arg(QString::fromStdString(method)).arg(QString::fromStdString(solverName(p.solver))).arg(p.fairingRounds).arg(p.markerWeight),
         std::move(s), kCorrespondenceParams);
}

void setTransferSettings(Document& doc, const TransferSettings& t) {
    const auto& c = doc.project().transferSettings;
    if (c == t) return;
    DocState s = doc.state();
    // Step 4 computes its correspondence on the posed source: turning the pose fit on or off makes it stale.
    if (c.poseFit != t.poseFit) touch(doc, s, Stage::Correspondence);
    s.project.transferSettings = t;
    touch(doc, s, Stage::Transfer);
    push(doc,
         QObject::tr("Transfer settings (match within %1 %, %2°, %3 smoothing passes, skin stiffness %4, marker pull "
                     "%5, pose fit %6)")
             .arg(100 * t.maxDistance)
             .arg(t.maxNormalAngle)
             .arg(t.smoothingIterations)
             .arg(t.skinStiffness)
             .arg(t.markerPull)
             .arg(t.poseFit ? QObject::tr("on") : QObject::tr("off")),
         std::move(s), kTransferSettings);
}

void setExportSettings(Document& doc, const ExportSettings& e) {
    const auto& c = doc.project().exportSettings;
    if (c.format == e.format && c.maxInfluences == e.maxInfluences && c.path == e.path) return;
    DocState s = doc.state();
    s.project.exportSettings = e;
    push(doc, QObject::tr("Export settings"), std::move(s), kExportSettings);
}

void placeJoint(Document& doc, const std::string& joint, const Eigen::Vector3d& position) {
    DocState s = doc.state();
    if (!s.transferred || !s.source) return;
    const int j = s.transferred->skeleton.find(joint);
    if (j < 0) return;
    if ((s.transferred->skeleton.joints[j].globalBind.block<3, 1>(0, 3) - position).norm() < 1e-12) return;
    auto& list = s.project.jointPlacements;
    auto it = std::find_if(list.begin(), list.end(), [&](const JointPlacement& p) { return p.joint == joint; });
    if (it != list.end()) it->position = position;
    else list.push_back({joint, position});
    s.transferred = std::make_shared<const Character>(placeJoints(*s.transferred, s.source->character, {{joint, position}}));
    push(doc, QObject::tr("Place joint %1 at (%2, %3, %4)").arg(QString::fromStdString(joint))
                  .arg(position.x(), 0, 'f', 3).arg(position.y(), 0, 'f', 3).arg(position.z(), 0, 'f', 3),
         std::move(s), kPlaceJoint, j);
}

void editWeights(Document& doc, const std::map<int, std::vector<Influence>>& edits, const QString& text) {
    DocState s = doc.state();
    if (!s.transferred || !s.target || s.transferred->vertexCount() != s.target->character.vertexCount()) return;
    s.weightEdits = edits;
    s.transferred = withWeightEdits(*s.transferred, s.target->welded, edits);
    push(doc, text, std::move(s));
}

void applyCandidates(Document& doc, const CandidateResult& source, const CandidateResult& target, quint64 basis) {
    DocState s = doc.state();
    s.project.sourceCandidates = std::make_shared<const CandidateResult>(source);
    s.project.targetCandidates = std::make_shared<const CandidateResult>(target);
    s.stamps.candidatesBasis = basis;
    s.stamps.candidatesStamp = doc.nextSerial();
    push(doc, QObject::tr("Compute marker candidates (%1 source, %2 target)").arg(source.heads.size()).arg(target.heads.size()),
         std::move(s));
}

void applyCorrespondence(Document& doc, std::shared_ptr<const CorrespondenceResult> result, quint64 basis,
                         std::shared_ptr<const Character> posedSource) {
    DocState s = doc.state();
    const int rounds = result->rounds;
    s.project.setCorrespondence(std::move(result));
    s.posedSource = std::move(posedSource);
    s.stamps.correspondenceBasis = basis;
    s.stamps.correspondenceStamp = doc.nextSerial();
    push(doc, QObject::tr("Compute correspondence (%1 rounds)").arg(rounds), std::move(s));
}

void applyTransfer(Document& doc, std::shared_ptr<const Character> rigged, quint64 basis, std::vector<double> reliability) {
    DocState s = doc.state();
    s.transferred = std::move(rigged);
    s.transferReliability = std::make_shared<const std::vector<double>>(std::move(reliability));
    if (s.transferred && s.target && !s.weightEdits.empty() && s.transferred->vertexCount() == s.target->character.vertexCount())
        s.transferred = withWeightEdits(*s.transferred, s.target->welded, s.weightEdits);  // the touch-up stays
    s.stamps.transferBasis = basis;
    s.stamps.transferStamp = doc.nextSerial();
    push(doc, QObject::tr("Transfer skeleton and skin"), std::move(s));
}

}  // namespace rt::ui::commands
