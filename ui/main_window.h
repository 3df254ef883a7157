#pragma once
#include <functional>
#include <QMainWindow>
#include <array>
#include <QElapsedTimer>
#include <QStringList>
#include <memory>

class QLabel;
class QPushButton;
class QStackedWidget;
class QProgressBar;
class QPlainTextEdit;
class QTableView;
class QTimer;
class QToolButton;
class QMenu;
class QAction;
class QVBoxLayout;

namespace rt {
struct Character;
struct MarkerPair;
struct Project;
}

namespace rt::ui {
namespace commands {
struct KeptMarkers;
}

class Document;
class VtkViewport;
class StageWorker;
class MarkerTableModel;
class CharacterPanel;
class ExportPage;
class StepPage;
class LoadPage;
class CandidatesPage;
class MarkersPage;
class CorrespondencePage;
class TransferPage;
class PreviewPage;
class StageLauncher;
class SkinnedPositions;
class Timeline;
class WeightTools;
struct MirrorPlane;
struct LoadedCharacter;

/// The application window: step bar + two viewports + step page, dock panels, menus.
class MainWindow : public QMainWindow {
    Q_OBJECT
public:
    static constexpr int kStepCount = 7;
    explicit MainWindow(QWidget* parent = nullptr);
    ~MainWindow() override;

    Document* document() const { return m_doc; }
    VtkViewport* sourceView() const { return m_sourceView; }
    VtkViewport* targetView() const { return m_targetView; }
    StageWorker* worker() const { return m_worker; }
    MarkerTableModel* markerModel() const { return m_markerModel; }
    QTableView* markerTable() const { return m_markerTable; }
    int currentStep() const { return m_step; }
    /// Empty when the current step's Next is allowed, otherwise why not.
    QString nextBlockedReason() const;
    QString lastError() const { return m_lastError; }
    bool quietDialogs() const { return m_quiet; }
    /// Tests and the screenshot tour: failures go to the log (and lastError) instead of modal dialogs.
    void setQuietDialogs(bool q) { m_quiet = q; }
    /// Asks where a project's missing input file is now (default: a file dialog); returns "" to give up.
    using FileLocator = std::function<QString(const QString& missingFile, const QString& startDir)>;
    void setFileLocator(FileLocator locator) { m_locator = std::move(locator); }
    /// Asks where to save (default: a file dialog with `proposal` and `filter`); returns "" to give up.
    using SaveFileChooser = std::function<QString(const QString& title, const QString& proposal, const QString& filter)>;
    void setSaveFileChooser(SaveFileChooser chooser) { m_saveChooser = std::move(chooser); }
    /// The keyboard and mouse bindings, one a line (Help ▸ Keyboard and mouse).
    QString shortcutsText() const;

    // Actions (also reached from menus / buttons). Stages are asynchronous: watch worker().
    bool loadInputs(const QString& source, const QString& target);
    bool loadInput(int side, const QString& path);
    bool openProject(const QString& path);
    bool saveProjectAs(const QString& path);
    bool runCandidates();
    /// Step 3's "Suggest pairs" (issue 18; ui/steps/suggested_pairs.cpp): runs in the worker; false if it cannot start.
    bool suggestPairs();
    /// Accepts the suggested pairs selected in the marker table (or all of them): one undo step.
    int acceptSuggestedPairs(bool all);
    bool runCorrespondence();
    bool runTransfer();
    bool exportResult(const QString& path);
    /// Marker files (core/markers/marker_io.h): import replaces the pairs (one undoable step).
    bool importMarkers(const QString& path);
    bool exportMarkers(const QString& path);
    void goToStep(int step);
    bool hasCandidatesStage() const;
    bool hasCorrespondenceStage() const;
    bool hasTransferStage() const;
    /// "fitted" when computeCorrespondence is built in and chosen, else "closest" (the baseline).
    std::string effectiveCorrespondenceMethod() const;

    // Preview.
    void setClip(int clip);
    void setPlaying(bool on);
    bool isPlaying() const;
    void setPlaybackTime(double seconds);
    double playbackTime() const { return m_time; }
    /// Clip seconds played since the start of the session (not wrapped at the clip's end).
    double playedSeconds() const { return m_played; }
    void setHeatJoint(int joint);
    int heatJoint() const { return m_heatJointIndex; }
    void setResidualHeat(bool on);

    /// Selects marker pair `row` and centres both views on its vertices (marker table double-click).
    void jumpToPair(int row);
    /// Offers to recover the autosave left by a crashed session (called at startup).
    void offerRecovery();
    /// Opens the autosave as unsaved work of its original project; false if there is none.
    bool recoverAutosave();
    /// Writes the recovery copy now if there are unsaved changes (the timer calls it every 3 minutes).
    void autosave();
    QString autosavePath() const;
    /// Default dock layout (also View ▸ Reset layout).
    void resetLayout();
    /// Frame selected (View menu, "."): both views on the selected marker pair, else on the chosen joint,
    /// else on the whole meshes.
    void frameSelected();
    /// Saves screenshots of a whole transfer to `dir` (hidden --screenshot-tour); returns false on failure.
    bool runScreenshotTour(const QString& dir, const QString& source, const QString& target, const QString& markers = {});

protected:
    void closeEvent(QCloseEvent* e) override;

private:
    // ui/main_window_layout.cpp: the frame (step bar, views, page area, docks) and the menus.
    void buildUi();
    void buildStepBar(QVBoxLayout* col);
    void buildViews(QVBoxLayout* col);
    void buildPageArea(QVBoxLayout* col);
    /// One widget per step (ui/steps/), wired to the window's actions.
    void buildStepPages();
    void buildDocks();
    QWidget* buildMarkerBox();
    QWidget* buildLogBox();
    void buildMenus();
    void buildFileMenu();
    void buildEditMenu();
    void buildViewMenu();
    /// Step 6's page's widgets wired to the preview (ui/steps/preview_actions.cpp).
    void connectPreviewPage();
    QWidget* buildViewPane(VtkViewport* view, const QString& title, QLabel** label);
    static QString stepTitle(int step);
    /// The screenshot tour's parts (ui/screenshot_tour.cpp): pairs picked without a marker file (candidates
    /// by height), and the views after the export shot (frame selected, colour views, timeline and weights).
    void pairCandidatesByHeight();
    bool tourViews(const std::function<bool(const QString&)>& grabTo);
    /// The document's and the worker's signals (main_window.cpp).
    void connectDocument();
    void connectWorker();
    void connectViews();
    /// Advances the preview's clip by the real time since the last tick.
    void playTick();
    /// The project's inputs checked and read again (main_window_files.cpp): a missing input is asked for.
    bool locateInputs(Project& project, const QString& projectPath);
    void applyOpenedProject(const Project& p, const QString& abs, std::shared_ptr<const LoadedCharacter> s,
                            std::shared_ptr<const LoadedCharacter> t);
    void refreshViews();
    void refreshMarkers();
    void refreshCandidates();
    void refreshSkeletons();
    void refreshHeat();
    /// The colour views' vertex colours: dominant joint, all influences (source, rigged target), trust.
    void refreshJointColors();
    /// The status bar: the hint for what the user does now (permanent) and the last log message.
    void buildStatusBar();
    /// The Play menu: play, frame and key steps, the loop range (step 6).
    void buildPlayMenu();
    /// A pair the user picked: added, with its mirror image in the same undo step under symmetric placement.
    void addPickedPair(const MarkerPair& pair);
    /// The inputs' mirror planes (computed once per pair of inputs); null without both inputs.
    const std::pair<MirrorPlane, MirrorPlane>* mirrorPlanes();
    void logMirrorPlanes();
    /// Moves the preview to `seconds` (clamped to the clip) from a frame or key step.
    void stepTo(double seconds);
    /// Hides or shows the joints that drive no vertex in the joint lists (step 6's "hide prop joints").
    void refreshPropJoints();
    void refreshStatus();
    QString currentHint() const;
    void refreshStepBar();
    void refreshTitle();
    void onPicked(int side, int vertex, Qt::KeyboardModifiers modifiers);
    void applyPose();
    /// The clip the views show: the chosen one in the preview (step 6), else the bind pose (-1).
    int shownClip() const;
    /// Asks for a file to save (the SaveFileChooser, or a dialog adding `suffix`).
    QString chooseSaveFile(const QString& title, const QString& proposal, const QString& filter, const QString& suffix);
    /// The export path the user means: asked for when empty, with the format's extension when it has none.
    QString resolvedExportPath(const QString& path);
    /// The source as the views show it: posed onto the target on step 4 (DocState::posedSource), else as loaded.
    const Character& shownSource() const;
    void log(const QString& msg);
    /// "kept all 23 marker pairs ..." after a new input (`side` 0 source, 1 target, 2 both).
    void logKeptMarkers(const commands::KeptMarkers& kept, int side);
    void reportFailure(const QString& stage, const QString& msg);
    bool maybeSave();
    bool save();
    bool saveAs();
    void addRecent(const QString& path);
    void rebuildRecentMenu();

    Document* m_doc = nullptr;
    StageWorker* m_worker = nullptr;
    MarkerTableModel* m_markerModel = nullptr;
    VtkViewport* m_sourceView = nullptr;
    VtkViewport* m_targetView = nullptr;
    QLabel* m_sourceLabel = nullptr;
    QLabel* m_targetLabel = nullptr;
    CharacterPanel* m_sourcePanel = nullptr;
    CharacterPanel* m_targetPanel = nullptr;
    QTableView* m_markerTable = nullptr;
    QPlainTextEdit* m_log = nullptr;
    QProgressBar* m_progress = nullptr;
    QPushButton* m_cancel = nullptr;
    QLabel* m_progressLabel = nullptr;
    QStackedWidget* m_pages = nullptr;
    QList<QToolButton*> m_stepButtons;
    QPushButton* m_back = nullptr;
    QPushButton* m_next = nullptr;
    QLabel* m_reason = nullptr;
    QMenu* m_recentMenu = nullptr;
    QTimer* m_autosave = nullptr;
    QTimer* m_playTimer = nullptr;
    QAction* m_moveMode = nullptr;   ///< Edit ▸ Move markers (M): a click moves the selected pair's marker
    QAction* m_symmetric = nullptr;  ///< Edit ▸ Symmetric placement (Shift+M)
    /// The inputs' mirror planes (source, target), found when symmetric placement first needs them.
    std::shared_ptr<const std::pair<MirrorPlane, MirrorPlane>> m_planes;
    QLabel* m_statusHint = nullptr;  ///< the status bar's hint for what the user does now
    ExportPage* m_exportPage = nullptr;
    WeightTools* m_weightTools = nullptr;
    std::unique_ptr<SkinnedPositions> m_sourceSkin, m_targetSkin;  ///< playback: skins flattened per shown character
    int m_step = 0;
    bool m_quiet = false;
    FileLocator m_locator;
    SaveFileChooser m_saveChooser;
    QString m_lastError;
    int m_pendingSource = -1, m_pendingTarget = -1;

    // Step pages (ui/steps/), in step order in m_pages.
    std::array<StepPage*, kStepCount> m_stepPages{};
    LoadPage* m_loadPage = nullptr;
    CandidatesPage* m_candidatesPage = nullptr;
    MarkersPage* m_markersPage = nullptr;
    CorrespondencePage* m_correspondencePage = nullptr;
    TransferPage* m_transferPage = nullptr;
    PreviewPage* m_previewPage = nullptr;
    StageLauncher* m_launcher = nullptr;
    void refreshJointEditor();
    /// Step 5's joint being placed: its index in the transferred rig, -1 if none (no rig, no editor).
    int jointBeingPlaced() const;
    /// The preview page's timeline (the Play menu steps and loops it).
    Timeline* m_timeline = nullptr;

    QByteArray m_defaultState;
    int m_clipIndex = -1;
    double m_time = 0;
    double m_played = 0;
    QElapsedTimer m_playClock;
    int m_heatJointIndex = -1;
    bool m_residual = false;
};

}  // namespace rt::ui
