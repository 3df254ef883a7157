#include "ui/workers/stage_launcher.h"

#include <QElapsedTimer>
#include <QFileInfo>
#include <QStringList>
#include <QUndoStack>

#include "core/error.h"
#include "core/io/character_io.h"
#include "core/pipeline/input_checks.h"
#include "core/pipeline/project_stages.h"
#include "ui/commands/commands.h"
#include "ui/document.h"
#include "ui/workers/built_stages.h"
#include "ui/workers/stage_worker.h"
#ifdef RT_HAVE_CANDIDATES
#include "core/markers/candidates.h"
#endif

namespace rt::ui {

namespace {

std::shared_ptr<const LoadedCharacter> loadOne(const QString& path, const rt::Progress& progress) {
    progress.update(0.0, "reading " + QFileInfo(path).fileName().toStdString());
    QElapsedTimer t;
    t.start();
    auto lc = std::make_shared<LoadedCharacter>();
    lc->path = QFileInfo(path).absoluteFilePath().toStdString();
    lc->character = loadCharacter(lc->path);
    progress.update(0.7, "welding");
    lc->welded = weldSurface(lc->character);
    checkWeldedSurface(lc->character, lc->welded, lc->path);  // a wild vertex: say which, not fail later
    lc->loadMs = t.nsecsElapsed() / 1e6;
    return lc;
}

/// "posed the source: arm_L 45.0°, arm_R 45.0°" (largest turn first), or why it was not posed.
QString poseFitSummary(const ArticulatedPrefitResult& fit, const Skeleton& skeleton, bool enabled) {
    if (!enabled) return QObject::tr("pose fit off: the source keeps its own pose");
    std::vector<std::pair<double, int>> turned;
    for (int j = 0; j < static_cast<int>(fit.turnDegrees.size()) && j < skeleton.jointCount(); ++j)
        if (std::abs(fit.turnDegrees[j]) >= 0.05) turned.push_back({std::abs(fit.turnDegrees[j]), j});
    QStringList lengths;
    for (int j = 0; j < static_cast<int>(fit.lengthFactor.size()) && j < skeleton.jointCount(); ++j)
        if (std::abs(fit.lengthFactor[j] - 1.0) >= 5e-4)
            lengths << QString("%1 ×%2").arg(QString::fromStdString(skeleton.joints[j].name)).arg(fit.lengthFactor[j], 0, 'f', 3);
    const QString lengthText = lengths.isEmpty() ? QString() : QObject::tr("; bone lengths: %1").arg(lengths.join(", "));
    if (!fit.posed || turned.empty())
        return lengths.isEmpty() ? QObject::tr("pose fit: the source already stands like the target (no joint turned)")
                                 : QObject::tr("pose fit: no joint turned") + lengthText;
    std::sort(turned.begin(), turned.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    QStringList parts;
    for (const auto& [deg, j] : turned)
        parts << QString("%1 %2°").arg(QString::fromStdString(skeleton.joints[j].name)).arg(deg, 0, 'f', 1);
    return QObject::tr("posed the source: %1").arg(parts.join(", ")) + lengthText;
}

/// The inputs of a stage, for naming the files behind the core's placeholders ("<source>", "<markers>").
struct StageFiles {
    JobFiles files;
    std::string largest;  ///< the larger input, which an out-of-memory message names
    long long vertices = -1;
};

StageFiles stageFiles(const Document& doc) {
    StageFiles s;
    if (doc.source()) s.files.source = doc.source()->path;
    if (doc.target()) s.files.target = doc.target()->path;
    s.files.markers = QObject::tr("the marker pairs (step 3)").toStdString();
    const LoadedCharacter* big = doc.source();
    if (doc.target() && (!big || doc.target()->character.vertexCount() >= big->character.vertexCount())) big = doc.target();
    if (big) s.largest = big->path, s.vertices = big->character.vertexCount();
    return s;
}

/// Runs a stage's work; an InputError names its file, std::bad_alloc becomes "not enough memory for FILE".
std::function<void()> namingInputs(const StageFiles& s, const std::function<std::function<void()>()>& work) {
    try {
        return work();
    } catch (const InputError& e) {
        throw nameInputFile(e, s.files);
    } catch (const std::bad_alloc&) {
        throw Error(outOfMemoryMessage(s.largest, s.vertices));
    }
}

}  // namespace

StageLauncher::StageLauncher(Document* doc, StageWorker* worker, QObject* parent)
    : QObject(parent), m_doc(doc), m_worker(worker) {}

bool StageLauncher::load(const QString& source, const QString& target, LoadedPair apply) {
    return m_worker->start(tr("Load"), [source, target, apply](const rt::Progress& pr) -> std::function<void()> {
        std::shared_ptr<const LoadedCharacter> s, t;
        if (!source.isEmpty()) s = loadOne(source, pr.sub(0, 0.5));
        if (!target.isEmpty()) t = loadOne(target, pr.sub(0.5, 1.0));
        pr.update(1.0, "done");
        return [apply, s, t] { apply(s, t); };
    });
}

bool StageLauncher::candidates() {
#ifdef RT_HAVE_CANDIDATES
    if (!m_doc->source() || !m_doc->target()) return false;
    const TriMesh src = m_doc->source()->welded.mesh;
    const TriMesh tgt = m_doc->target()->welded.mesh;
    const auto [ps, pt] = candidateParamsOf(m_doc->project());
    const quint64 basis = m_doc->currentBasis(Stage::Candidates);
    Document* doc = m_doc;
    return m_worker->start(tr("Candidates"), [=](const rt::Progress& pr) -> std::function<void()> {
        CandidateResult rs = computeCandidates(src, ps, pr.sub(0, 0.66));
        CandidateResult rt = computeCandidates(tgt, pt, pr.sub(0.66, 1.0));
        return [doc, rs, rt, basis] { commands::applyCandidates(*doc, rs, rt, basis); };
    });
#else
    return false;
#endif
}

std::string StageLauncher::effectiveCorrespondenceMethod() const {
    return correspondenceMethodName(correspondenceMethodOf(m_doc->project(), correspondenceBuiltIn()));
}

bool StageLauncher::correspondence() {
    if (!m_doc->source() || !m_doc->target()) return false;
    const auto source = m_doc->state().source;  // shared, immutable: no copy needed
    const auto target = m_doc->state().target;
    const MarkerSet markers = m_doc->project().markers;
    const TransferParams transfer = transferParamsOf(m_doc->project(), correspondenceBuiltIn());
    const quint64 basis = m_doc->currentBasis(Stage::Correspondence);
    Document* doc = m_doc;
    const StageFiles files = stageFiles(*m_doc);
    const auto work = [=](const rt::Progress& pr) -> std::function<void()> {
        CorrespondenceStage st = correspondenceStage(source->character, source->welded, target->welded.mesh, markers, transfer, pr);
        QString poseNote;
        if (st.poseFitRan) {
            poseNote = poseFitSummary(st.prefit, source->character.skeleton, transfer.prefit.enabled);
            for (const auto& w : st.prefit.warnings) poseNote += QObject::tr("\n  pose fit warning: %1").arg(QString::fromStdString(w));
        }
        return [this, doc, r = std::make_shared<const CorrespondenceResult>(std::move(st.result)), basis, posed = st.posedSource, poseNote] {
            if (!poseNote.isEmpty()) emit message(tr("  %1").arg(poseNote));
            commands::applyCorrespondence(*doc, r, basis, posed);
        };
    };
    return m_worker->start(tr("Correspondence"), [work, files](const rt::Progress& pr) {
        return namingInputs(files, [&] { return work(pr); });
    });
}

bool StageLauncher::transfer() {
#ifdef RT_HAVE_TRANSFER
    if (!m_doc->source() || !m_doc->target()) return false;
    const auto src = m_doc->state().source;  // shared, immutable: no copy needed
    const auto tgt = m_doc->state().target;
    const MarkerSet markers = m_doc->project().markers;
    // The correspondence of step 4 (current, or Transfer would be disabled), not a second computation.
    const TransferParams params =
        transferStageParams(m_doc->project(), m_doc->isStale(Stage::Correspondence), correspondenceBuiltIn());
    const bool poseFitOn = posesSource(params);
    const quint64 basis = m_doc->currentBasis(Stage::Transfer);
    Document* doc = m_doc;
    const StageFiles files = stageFiles(*m_doc);
    const auto work = [=](const rt::Progress& pr) -> std::function<void()> {
        auto res = std::make_shared<TransferResult>(transferRig(src->character, tgt->character, markers, params, pr));
        auto rig = std::make_shared<const Character>(res->character);
        return [this, doc, rig, res, basis, src, poseFitOn] {
            for (const auto& t : res->timings)
                emit message(tr("  %1: %2 s").arg(QString::fromStdString(t.stage)).arg(t.seconds, 0, 'f', 3));
            for (const auto& w : res->warnings) emit message(tr("  warning: %1").arg(QString::fromStdString(w)));
            emit message(tr("  %1 matched, %2 inpainted, %3 unreached vertices; %4 joints fitted on geometry")
                    .arg(res->matchedVertices).arg(res->inpaintedVertices).arg(res->unreachedVertices).arg(res->jointsFromGeometry));
            emit message(tr("  %1").arg(poseFitSummary(res->prefit, src->character.skeleton, poseFitOn)));
            if (!res->markerSlides.empty()) {
                QStringList moved;
                for (const auto& [name, d] : res->markerSlides)
                    moved << tr("%1 %2").arg(QString::fromStdString(name)).arg(d, 0, 'f', 3);
                emit message(tr("  slid along their bones by the markers (marker pull): %1").arg(moved.join(", ")));
            }
            const bool recomputed = m_recomputing && !doc->isDirty() && doc->undoStack()->count() == 0;
            commands::applyTransfer(*doc, rig, basis, res->reliability);
            // A reopened project's rig made again is no edit: no undo step, no unsaved changes.
            if (recomputed) doc->undoStack()->clear();
            m_recomputing = false;
        };
    };
    return m_worker->start(tr("Transfer"), [work, files](const rt::Progress& pr) {
        return namingInputs(files, [&] { return work(pr); });
    });
#else
    return false;
#endif
}

bool StageLauncher::exportRig(const QString& path) {
    const auto rig = m_doc->state().transferred;
    if (!rig) return false;
    const ExportOptions opt = exportOptionsOf(m_doc->project());
    const std::string p = path.toStdString();
    return m_worker->start(tr("Export"), [rig, opt, p, this](const rt::Progress& pr) -> std::function<void()> {
        pr.update(0.1, "writing");
        saveCharacter(*rig, p, opt);
        const QString qp = QString::fromStdString(p);
        return [this, qp] { emit message(tr("exported %1").arg(qp)); };
    });
}

}  // namespace rt::ui
