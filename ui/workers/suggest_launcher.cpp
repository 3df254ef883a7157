// StageLauncher::suggestPairs (issue 18): step 3's "Suggest pairs" on the worker's thread. In a file of its
// own so that the stage launcher's other stages stay as they are.
#include <QObject>
#include <QStringList>

#include "core/error.h"
#include "core/markers/suggest_markers.h"
#include "ui/commands/commands.h"
#include "ui/document.h"
#include "ui/workers/stage_launcher.h"
#include "ui/workers/stage_worker.h"

namespace rt::ui {

bool StageLauncher::suggestPairs() {
    if (!m_doc->source() || !m_doc->target()) return false;
    const auto source = m_doc->state().source;  // shared, immutable: no copy needed
    const auto target = m_doc->state().target;
    Document* doc = m_doc;
    return m_worker->start(tr("Suggest pairs"), [this, doc, source, target](const rt::Progress& pr) -> std::function<void()> {
        if (!source->character.isRigged())
            throw InputError(source->path, "the source is not rigged (no skeleton or no skin weights): nothing to suggest pairs for");
        std::shared_ptr<const MarkerSuggestion> s;
        try {
            s = std::make_shared<const MarkerSuggestion>(
                suggestMarkers(source->character.skeleton, source->welded.mesh,
                               weldedWeights(source->character, source->welded), target->welded.mesh, {}, pr));
        } catch (const InputError& e) {  // name the files, not "<source>" / "<target>"
            const std::string& file = e.path() == "<source>" ? source->path : e.path() == "<target>" ? target->path : e.path();
            throw InputError(file, e.problem());
        }
        return [this, doc, source, target, s] {
            if (doc->state().source != source || doc->state().target != target) {  // an input changed meanwhile
                emit message(tr("  the suggested pairs are for inputs no longer loaded: not applied"));
                return;
            }
            const int added = commands::applySuggestedPairs(*doc, s->markers().pairs);
            emit message(tr("  %1 pairs suggested (%2 added; %3 below confidence %4 dropped), surface distance after the "
                            "pose fit %5 % of the diagonal, %6 s")
                             .arg(s->pairs.size()).arg(added).arg(s->dropped.size()).arg(SuggestMarkersParams{}.minConfidence)
                             .arg(100 * s->alignmentDistance, 0, 'f', 2).arg(s->seconds, 0, 'f', 2));
            for (const auto& w : s->warnings) emit message(tr("  warning: %1").arg(QString::fromStdString(w)));
        };
    });
}

}  // namespace rt::ui
