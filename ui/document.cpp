#include "ui/document.h"

#include <algorithm>

#include "ui/weight_edits.h"

namespace rt::ui {

namespace {

bool sameMarkers(const MarkerSet& a, const MarkerSet& b) {
    if (a.size() != b.size()) return false;
    for (int i = 0; i < a.size(); ++i)
        if (a.pairs[i].source != b.pairs[i].source || a.pairs[i].target != b.pairs[i].target || a.pairs[i].name != b.pairs[i].name ||
            a.pairs[i].suggested != b.pairs[i].suggested || a.pairs[i].confidence != b.pairs[i].confidence)
            return false;
    return true;
}

bool sameCandidates(const std::shared_ptr<const CandidateResult>& a, const std::shared_ptr<const CandidateResult>& b) {
    if (a == b) return true;
    static const CandidateResult none;
    const CandidateResult& x = a ? *a : none;
    const CandidateResult& y = b ? *b : none;
    return x.heads == y.heads && x.clusterOf == y.clusterOf;
}

}  // namespace

Document::Document(QObject* parent) : QObject(parent) {}

void Document::setState(const DocState& s) {
    const DocState old = m_state;
    m_state = s;
    m_serial = std::max(m_serial, s.stamps.latest());
    const Project& a = old.project;
    const Project& b = s.project;
    if (old.source != s.source || old.target != s.target) emit inputsChanged();
    if (!sameCandidates(a.sourceCandidates, b.sourceCandidates) || !sameCandidates(a.targetCandidates, b.targetCandidates))
        emit candidatesChanged();
    if (!sameMarkers(a.markers, b.markers)) {
        if (m_selected >= b.markers.size()) m_selected = b.markers.size() - 1;
        emit markersChanged();
        emit selectionChanged(m_selected);
    }
    if (old.stamps.correspondenceStamp != s.stamps.correspondenceStamp || a.hasCorrespondence() != b.hasCorrespondence())
        emit correspondenceChanged();
    if (old.transferred != s.transferred) emit transferChanged();
    emit parametersChanged();
    emit staleChanged();
}

quint64 Document::currentBasis(Stage stage) const {
    return rt::currentBasis(m_state.stamps, results(), stage);
}

StageResults Document::results() const {
    return stageResults(m_state.project, m_state.source && m_state.target, m_state.transferred != nullptr);
}

bool Document::hasResult(Stage stage) const {
    return stage >= Stage::Load && stage < Stage::Count && results()[static_cast<int>(stage)];
}

bool Document::isStale(Stage stage) const { return rt::isStale(m_state.stamps, results(), stage); }

void Document::setFilePath(const QString& p) {
    m_path = p;
    emit filePathChanged(p);
}

Project Document::projectToSave() const {
    Project p = m_state.project;
    p.weightEdits = m_state.source ? namedWeightEdits(m_state.weightEdits, m_state.source->character.skeleton)
                                   : std::vector<WeightEdit>{};
    return p;
}

void Document::save(const QString& path) {
    saveProject(projectToSave(), path.toStdString());
    m_undo.setClean();
    setFilePath(path);
}

void Document::saveCopy(const QString& path) const { saveProject(projectToSave(), path.toStdString()); }

void Document::reset(const DocState& s, const QString& path) {
    m_undo.clear();
    m_selected = -1;
    setState(s);
    emit inputsChanged();
    emit candidatesChanged();
    emit markersChanged();
    emit correspondenceChanged();
    emit transferChanged();
    m_undo.setClean();
    setFilePath(path);
    emit selectionChanged(-1);
}

void Document::selectPair(int row) {
    if (row < -1 || row >= m_state.project.markers.size()) row = -1;
    if (row == m_selected) return;
    m_selected = row;
    emit selectionChanged(row);
}

}  // namespace rt::ui
