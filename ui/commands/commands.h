#pragma once
// One QUndoCommand per user action. Each holds the document state before and after (heavy parts are
// shared pointers, so this is cheap); marker drags/moves of the same pair merge via id()/mergeWith().
#include <QString>
#include <memory>
#include <vector>

#include "ui/document.h"

namespace rt::ui::commands {

/// Marker pairs a new input kept (their stored positions lie on it) and dropped.
struct KeptMarkers {
    int kept = 0, dropped = 0;
};
/// Sets the source (side 0) or target (side 1) input; clears the results that referred to the old one. The
/// marker pairs whose position on that side lies on the new surface (within 0.5 % of its diagonal) are kept,
/// moved to the nearest vertex; the others go (undo brings them back).
KeptMarkers setInput(Document& doc, int side, std::shared_ptr<const LoadedCharacter> loaded);
void addMarkerPair(Document& doc, const MarkerPair& pair, int row = -1);
/// Appends several pairs as one undo step (a pair and its mirror image).
void addMarkerPairs(Document& doc, const std::vector<MarkerPair>& pairs, const QString& text);
/// Suggested pairs (issue 18, "Suggest pairs" on step 3) as one undo step: the suggestions not yet accepted
/// are replaced by `suggested` (each kept with MarkerPair::suggested and its confidence); a suggestion on a
/// vertex another pair already uses is left out. Returns how many were added.
int applySuggestedPairs(Document& doc, const std::vector<MarkerPair>& suggested);
/// Accepts suggested pairs `rows` (no longer marked as suggested; the confidence stays) as one undo step;
/// rows not suggested are skipped. Returns how many were accepted.
int acceptMarkerPairs(Document& doc, std::vector<int> rows);
/// The rows of the suggested pairs not yet accepted.
std::vector<int> suggestedRows(const Document& doc);
/// Replaces all marker pairs (marker file import).
void setMarkers(Document& doc, const MarkerSet& markers, const QString& text);
void removeMarkerPairs(Document& doc, std::vector<int> rows);
/// Moves one end (side 0 source, 1 target) of pair `row` to welded vertex `vertex`. A suggested pair so
/// moved is the user's own: no longer suggested, no confidence.
void moveMarker(Document& doc, int row, int side, int vertex);
void reorderMarkerPair(Document& doc, int from, int to);
/// Names pair `row` ("hand_L"; kept in marker files and the project).
void renameMarkerPair(Document& doc, int row, const std::string& name);
void setCandidateParams(Document& doc, const CandidateParams& p);
void setCorrespondenceParams(Document& doc, const CorrespondenceParams& p, const std::string& method);
/// Transfer step settings; the transfer result becomes stale (and step 4's too when the pose fit is turned
/// on or off: step 4 computes on the posed source).
void setTransferSettings(Document& doc, const TransferSettings& t);
void setExportSettings(Document& doc, const ExportSettings& e);
/// Places a joint of the transferred rig by hand (bind position, character space): the rig changes at once
/// (placeJoints, the clips follow), and the placement is kept in the project for the next transfers.
/// Consecutive edits of one joint merge into one undo step. No-op without a rig or source.
void placeJoint(Document& doc, const std::string& joint, const Eigen::Vector3d& position);
/// Applies finished stage results; `basis` is Document::currentBasis() when the stage started.
void applyCandidates(Document& doc, const CandidateResult& source, const CandidateResult& target, quint64 basis);
/// `posedSource`: the source as step 4 posed it (null: not posed), shown on step 4.
void applyCorrespondence(Document& doc, std::shared_ptr<const CorrespondenceResult> result, quint64 basis,
                         std::shared_ptr<const Character> posedSource = nullptr);
/// Weight touch-up: `edits` (all of them: welded target vertex → weights) become the project's, and the rig
/// shows them at once. One undo step named `text`. No-op without a rig.
void editWeights(Document& doc, const std::map<int, std::vector<Influence>>& edits, const QString& text);
/// `reliability`: TransferResult::reliability (the trust colour view). The weight edits are applied to `rigged`.
void applyTransfer(Document& doc, std::shared_ptr<const Character> rigged, quint64 basis,
                   std::vector<double> reliability = {});

}  // namespace rt::ui::commands
