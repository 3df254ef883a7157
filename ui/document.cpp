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

bool sameCandidates(const CandidateResult& a, const CandidateResult& b) {
    return a.heads == b.heads && a.clusterOf == b.clusterOf;
}

}  // namespace

Document::Document(QObject* parent) : QObject(parent) {}

void Document::setState(const DocState& s) {
    const DocState old = m_state;
    m_state = s;
    for (quint64 v : s.touched) m_serial = std::max(m_serial, v);
    m_serial = std::max({m_serial, s.candidatesStamp, s.correspondenceStamp, s.transferStamp});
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
    if (old.correspondenceStamp != s.correspondenceStamp || a.hasCorrespondence != b.hasCorrespondence)
        emit correspondenceChanged();
    if (old.transferred != s.transferred) emit transferChanged();
    emit parametersChanged();
    emit staleChanged();
}

quint64 Document::currentBasis(Stage stage) const {
    quint64 b = 0;
    for (int i = 0; i <= static_cast<int>(stage) && i < 5; ++i) b = std::max(b, m_state.touched[i]);
    if (stage > Stage::Candidates && hasResult(Stage::Candidates)) b = std::max(b, m_state.candidatesStamp);
    if (stage > Stage::Correspondence && hasResult(Stage::Correspondence)) b = std::max(b, m_state.correspondenceStamp);
    return b;
}

bool Document::hasResult(Stage stage) const {
    switch (stage) {
        case Stage::Load: return m_state.source && m_state.target;
        case Stage::Candidates: return !m_state.project.sourceCandidates.heads.empty();
        case Stage::Markers: return m_state.project.markers.size() > 0;
        case Stage::Correspondence: return m_state.project.hasCorrespondence;
        case Stage::Transfer: return m_state.transferred != nullptr;
        default: return false;
    }
}

bool Document::isStale(Stage stage) const {
    if (!hasResult(stage)) return false;
    switch (stage) {
        case Stage::Candidates: return currentBasis(stage) > m_state.candidatesBasis;
        case Stage::Correspondence: return currentBasis(stage) > m_state.correspondenceBasis;
        case Stage::Transfer: return currentBasis(stage) > m_state.transferBasis;
        default: return false;
    }
}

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
