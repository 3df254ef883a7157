#include "ui/workers/stage_launcher.h"

#include <QElapsedTimer>
#include <QFileInfo>
#include <QStringList>
#include <QUndoStack>

#include "core/error.h"
#include "core/io/character_io.h"
#include "core/pipeline/input_checks.h"
#include "core/correspondence/rigid_fit.h"
#include "core/rig/skinning.h"
#include "ui/commands/commands.h"
#include "ui/document.h"
#include "ui/workers/built_stages.h"
#include "ui/workers/stage_worker.h"
#ifdef RT_HAVE_CANDIDATES
#include "core/markers/candidates.h"
#endif
#ifdef RT_HAVE_CORRESPONDENCE
#include "core/correspondence/correspondence.h"
#endif
#ifdef RT_HAVE_TRANSFER
#include "core/pipeline/transfer_pipeline.h"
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

#ifdef RT_HAVE_TRANSFER
/// The transfer's parameters from the project's settings (steps 4 and 5). Step 4 poses the source with
/// them (prepareSource), so its correspondence is the one transferRig would compute itself.
TransferParams transferParamsOf(const Project& project, bool fitted) {
    TransferParams params;
    params.correspondence = fitted ? CorrespondenceMethod::Fitted : CorrespondenceMethod::ClosestPoint;
    params.fitting = project.correspondenceParams;
    const TransferSettings& ts = project.transferSettings;
    params.prefit.enabled = ts.poseFit;
    params.skin.maxDistance = ts.maxDistance;
    params.skin.maxNormalAngle = ts.maxNormalAngle;
    params.skin.smoothingIterations = ts.smoothingIterations;
    params.skinStiffnessEnd = ts.skinStiffness;
    params.skeleton.markerPull = ts.markerPull;
    params.jointPlacements = project.jointPlacements;
    return params;
}
#endif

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
    CandidateParams ps = m_doc->project().candidateParams;
    CandidateParams pt = ps;
    ps.count = 2 * pt.count;  // method: the source gets 2k candidates, the target k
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
    return correspondenceBuiltIn() && m_doc->project().correspondenceMethod == "fitted" ? "fitted" : "closest";
}

bool StageLauncher::correspondence() {
    if (!m_doc->source() || !m_doc->target()) return false;
    const auto source = m_doc->state().source;  // shared, immutable: no copy needed
    const TriMesh tgt = m_doc->target()->welded.mesh;
    const MarkerSet markers = m_doc->project().markers;
    const CorrespondenceParams params = m_doc->project().correspondenceParams;
    const bool fitted = effectiveCorrespondenceMethod() == "fitted";
#ifdef RT_HAVE_TRANSFER
    const TransferParams transfer = transferParamsOf(m_doc->project(), fitted);
#endif
    const quint64 basis = m_doc->currentBasis(Stage::Correspondence);
    Document* doc = m_doc;
    const StageFiles files = stageFiles(*m_doc);
    const auto work = [=](const rt::Progress& pr) -> std::function<void()> {
        // The source posed onto the target first, as the transfer will pose it (same parameters): the
        // correspondence handed to step 5 is then the one transferRig would compute itself.
        TriMesh src = source->welded.mesh;
        std::shared_ptr<const Character> posed;
        QString poseNote;
#ifdef RT_HAVE_TRANSFER
        if (fitted && source->character.isRigged()) {  // the baseline never poses the source
            pr.update(0.0, "pose fit");
            PreparedSource prepared =
                prepareSource(source->character, source->welded, weldedWeights(source->character, source->welded), tgt,
                              markers, transfer, pr.sub(0.0, 0.1));
            src = prepared.surface.mesh;
            if (prepared.prefit.posed) posed = std::make_shared<const Character>(std::move(prepared.character));
            poseNote = poseFitSummary(prepared.prefit, source->character.skeleton, transfer.prefit.enabled);
            for (const auto& w : prepared.prefit.warnings)
                poseNote += QObject::tr("\n  pose fit warning: %1").arg(QString::fromStdString(w));
        }
#endif
        const rt::Progress rest = pr.sub(poseNote.isEmpty() ? 0.0 : 0.1, 1.0);
        CorrespondenceResult r;
        if (fitted) {
#ifdef RT_HAVE_CORRESPONDENCE
            r = computeCorrespondence(src, tgt, markers, params, rest);
#endif
        } else {
            rest.update(0.05, "closest points");
            r = closestPointCorrespondence(src, tgt, markers);
        }
        if (r.markerResidual.empty()) {
            // Marker residual: distance of each aligned source marker from its target marker (bbox-diag units).
            const double diag = std::max(1e-12, boundingBoxDiagonal(tgt.V));
            for (const auto& m : markers.pairs) {
                const Eigen::Vector4d x = r.alignment * src.V.row(m.source).transpose().homogeneous();
                r.markerResidual.push_back((x.head<3>() - tgt.V.row(m.target).transpose()).norm() / diag);
            }
        }
        pr.update(1.0, "done");
        return [this, doc, r, basis, posed, poseNote] {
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
    TransferParams params = transferParamsOf(m_doc->project(), effectiveCorrespondenceMethod() == "fitted");
    // The correspondence of step 4 (current, or Transfer would be disabled), not a second computation.
    if (m_doc->project().hasCorrespondence && !m_doc->isStale(Stage::Correspondence)) params.givenCorrespondence = m_doc->project().correspondence;
    const bool poseFitOn = params.prefit.enabled && params.correspondence == CorrespondenceMethod::Fitted;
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
    ExportOptions opt;
    opt.maxInfluences = m_doc->project().exportSettings.maxInfluences;
    const std::string p = path.toStdString();
    return m_worker->start(tr("Export"), [rig, opt, p, this](const rt::Progress& pr) -> std::function<void()> {
        pr.update(0.1, "writing");
        saveCharacter(*rig, p, opt);
        const QString qp = QString::fromStdString(p);
        return [this, qp] { emit message(tr("exported %1").arg(qp)); };
    });
}

}  // namespace rt::ui
