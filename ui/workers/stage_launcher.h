#pragma once
// Starts the pipeline's stages for the window: takes copies of the document's inputs, runs the stage on the
// StageWorker's thread, and applies the result to the document (one undoable command) on the GUI thread.
#include <QObject>
#include <functional>
#include <memory>
#include <string>

namespace rt::ui {

class Document;
class StageWorker;
struct LoadedCharacter;

class StageLauncher : public QObject {
    Q_OBJECT
public:
    StageLauncher(Document* doc, StageWorker* worker, QObject* parent = nullptr);

    using LoadedPair = std::function<void(std::shared_ptr<const LoadedCharacter>, std::shared_ptr<const LoadedCharacter>)>;
    /// Reads and welds `source` and/or `target` (an empty path is skipped), then calls `apply` with both.
    bool load(const QString& source, const QString& target, LoadedPair apply);
    /// The stages; false if one is running, the inputs are missing, or the stage is not in this build.
    bool candidates();
    bool correspondence();
    bool transfer();
    /// Step 3's "Suggest pairs" (core/markers/suggest_markers.h; ui/workers/suggest_launcher.cpp): the
    /// suggestions replace the ones not yet accepted (one undo step). False if a stage runs or an input is missing.
    bool suggestPairs();
    /// Writes the transferred rig to `path` with the project's export settings.
    bool exportRig(const QString& path);

    /// "fitted" when computeCorrespondence is built in and chosen, else "closest" (the baseline).
    std::string effectiveCorrespondenceMethod() const;
    /// The next transfer makes a reopened project's rig again: no edit, so no undo step and no unsaved changes.
    void setRecomputing(bool on) { m_recomputing = on; }
    bool recomputing() const { return m_recomputing; }

signals:
    /// What a stage reports when its result is applied (timings, warnings, the pose fit).
    void message(const QString& text);

private:
    Document* m_doc = nullptr;
    StageWorker* m_worker = nullptr;
    bool m_recomputing = false;
};

}  // namespace rt::ui
