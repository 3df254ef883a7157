#pragma once
// The open project: rt::Project plus the loaded characters and stage results, and the undo stack.
#include <QObject>
#include <QString>
#include <QUndoStack>
#include <array>
#include <map>
#include <memory>

#include "core/mesh/character.h"
#include "core/pipeline/stages.h"
#include "core/project/project.h"

namespace rt::ui {

/// A loaded input: the character and its welded surface (the marker/correspondence index space).
struct LoadedCharacter {
    std::string path;
    Character character;
    WeldedSurface welded;
    double loadMs = 0;
};

/// Everything an undo step can restore. Heavy parts are shared (immutable once made).
struct DocState {
    Project project;
    std::shared_ptr<const LoadedCharacter> source, target;
    std::shared_ptr<const Character> transferred;  ///< the rigged target after step 5
    /// #target welded V: 1 matched, 0 inpainted (the trust view); shared like the rig (null: none).
    std::shared_ptr<const std::vector<double>> transferReliability;
    /// Weight touch-up: welded target vertex → the weights the user gave it, applied on every transfer.
    std::map<int, std::vector<Influence>> weightEdits;
    /// The source as step 4 posed it onto the target (prepareSource; the correspondence indexes its welded
    /// surface, which has the source's vertex order); null when the pose fit kept the source as it is, was
    /// off, or step 4 has not run in this session (a reopened project's correspondence keeps its result).
    std::shared_ptr<const Character> posedSource;
    StageStamps stamps;  ///< input changes and what each result was computed on (core/pipeline/project_stages.h)
    /// One key per marker pair (its colour), kept when other pairs are deleted or reordered; empty or of
    /// another size (a project just opened): the row numbers.
    std::vector<int> markerKeys;
    int nextMarkerKey = 0;
};

/// The colour key of marker pair `row` (DocState::markerKeys, else the row).
inline int markerKey(const DocState& s, int row) {
    return s.markerKeys.size() == s.project.markers.pairs.size() && row >= 0 && row < static_cast<int>(s.markerKeys.size())
               ? s.markerKeys[row]
               : row;
}

/// Owns the project state and the QUndoStack; signals changes to models, panels and viewports.
/// Only commands (ui/commands) change the state.
class Document : public QObject {
    Q_OBJECT
public:
    explicit Document(QObject* parent = nullptr);

    const DocState& state() const { return m_state; }
    const Project& project() const { return m_state.project; }
    const LoadedCharacter* source() const { return m_state.source.get(); }
    const LoadedCharacter* target() const { return m_state.target.get(); }
    QUndoStack* undoStack() { return &m_undo; }

    /// Replaces the state (called by commands only); emits the signals for what differs.
    void setState(const DocState& s);
    quint64 nextSerial() { return ++m_serial; }
    /// The basis a result of `stage` would be computed on now (rt::currentBasis).
    quint64 currentBasis(Stage stage) const;
    bool hasResult(Stage stage) const;
    /// A result exists but an earlier input changed since it was computed (rt::isStale).
    bool isStale(Stage stage) const;

    QString filePath() const { return m_path; }
    void setFilePath(const QString& p);
    bool isDirty() const { return !m_undo.isClean(); }
    /// Saves to `path` (atomically) and marks the stack clean. \throws rt::Error.
    void save(const QString& path);
    /// Writes a recovery copy without touching the clean state or the path. \throws rt::Error.
    void saveCopy(const QString& path) const;
    /// The project as saved: the state's project with the weight touch-up by joint name.
    Project projectToSave() const;
    /// Starts fresh from a loaded project (clears undo history); characters are attached by the caller.
    void reset(const DocState& s, const QString& path);

    int selectedPair() const { return m_selected; }
    void selectPair(int row);

signals:
    void inputsChanged();
    void markersChanged();
    void candidatesChanged();
    void correspondenceChanged();
    void transferChanged();
    void parametersChanged();
    void selectionChanged(int row);
    void filePathChanged(const QString& path);
    void staleChanged();

private:
    StageResults results() const;

    DocState m_state;
    QUndoStack m_undo;
    QString m_path;
    int m_selected = -1;
    quint64 m_serial = 0;
};

}  // namespace rt::ui
