#include "ui/models/marker_table_model.h"

#include <QColor>
#include <QFont>
#include <algorithm>
#include <cmath>

#include "ui/commands/commands.h"
#include "ui/document.h"
#include "ui/models/marker_colors.h"

namespace rt::ui {

MarkerTableModel::MarkerTableModel(Document* doc, QObject* parent) : QAbstractTableModel(parent), m_doc(doc) {
    // The document is the single source of truth: every change (also undo/redo) refreshes the view. With
    // as many rows as before only the data changes: a reset would delete an open editor under the view's
    // feet ("closeEditor called with an editor that does not belong to this view") and drop the selection.
    auto reset = [this] {
        if (rowCount() == m_rows) {
            if (m_rows > 0) emit dataChanged(index(0, 0), index(m_rows - 1, ColumnCount - 1));
            return;
        }
        beginResetModel();
        m_rows = rowCount();
        endResetModel();
    };
    connect(doc, &Document::markersChanged, this, reset);
    connect(doc, &Document::correspondenceChanged, this, reset);
    connect(doc, &Document::inputsChanged, this, reset);
    connect(doc, &Document::staleChanged, this, [this] {
        if (rowCount() > 0) emit dataChanged(index(0, Residual), index(rowCount() - 1, Status));
    });
}

int MarkerTableModel::rowCount(const QModelIndex& parent) const {
    return parent.isValid() ? 0 : m_doc->project().markers.size();
}

int MarkerTableModel::columnCount(const QModelIndex& parent) const { return parent.isValid() ? 0 : ColumnCount; }

QVariant MarkerTableModel::data(const QModelIndex& index, int role) const {
    const auto& pairs = m_doc->project().markers.pairs;
    if (!index.isValid() || index.row() >= static_cast<int>(pairs.size())) return {};
    const auto& p = pairs[index.row()];
    const auto& proj = m_doc->project();
    const bool hasResidual = proj.hasCorrespondence() && index.row() < static_cast<int>(proj.markerResidual.size()) &&
                             std::isfinite(proj.markerResidual[index.row()]);  // NaN: the pair changed since
    if (role == Qt::DisplayRole || role == Qt::EditRole) {
        switch (index.column()) {
            case Number: return index.row() + 1;
            case Name: return QString::fromStdString(p.name);
            case SourceVertex: return p.source;
            case TargetVertex: return p.target;
            case Residual:
                return hasResidual ? QVariant(QString::number(proj.markerResidual[index.row()], 'g', 3)) : QVariant("—");
            case Status: {
                const int nS = m_doc->source() ? m_doc->source()->welded.mesh.vertexCount() : 0;
                const int nT = m_doc->target() ? m_doc->target()->welded.mesh.vertexCount() : 0;
                if (p.source < 0 || p.source >= nS || p.target < 0 || p.target >= nT) return tr("invalid vertex");
                for (int r = 0; r < index.row(); ++r)
                    if (pairs[r].source == p.source || pairs[r].target == p.target) return tr("duplicate of %1").arg(r + 1);
                if (p.suggested) return tr("suggested %1").arg(std::max(0.0, p.confidence), 0, 'f', 2);
                if (!proj.hasCorrespondence()) return tr("paired");
                return m_doc->isStale(Stage::Correspondence) ? tr("stale") : tr("fitted");
            }
        }
    }
    if (role == Qt::FontRole && p.suggested) {  // a suggestion not yet accepted (issue 18)
        QFont f;
        f.setItalic(true);
        return f;
    }
    if (role == Qt::ToolTipRole && (p.suggested || p.confidence >= 0))
        return p.suggested ? tr("Suggested pair, confidence %1: accept it, move a marker or delete it").arg(p.confidence, 0, 'f', 2)
                           : tr("Accepted suggestion, confidence %1").arg(p.confidence, 0, 'f', 2);
    if (role == Qt::DecorationRole && index.column() == Number) return markerColor(markerKey(m_doc->state(), index.row()));
    if (role == Qt::TextAlignmentRole && index.column() != Status && index.column() != Name) return int(Qt::AlignRight | Qt::AlignVCenter);
    return {};
}

QVariant MarkerTableModel::headerData(int section, Qt::Orientation o, int role) const {
    if (o != Qt::Horizontal) return {};
    if (role == Qt::ToolTipRole) {
        if (section == Name) return tr("The marker's name (kept in marker files; double-click to edit)");
        if (section == SourceVertex) return tr("Vertex of the source's welded surface (double-click to edit)");
        if (section == TargetVertex) return tr("Vertex of the target's welded surface (double-click to edit)");
        if (section == Residual) return tr("Distance of the aligned pair after step 4, share of the target's diagonal");
        return {};
    }
    if (role != Qt::DisplayRole) return {};
    switch (section) {  // short headers: the panel is narrow and the Status column must show in full
        case Number: return tr("Pair");
        case Name: return tr("Name");
        case SourceVertex: return tr("Source");
        case TargetVertex: return tr("Target");
        case Residual: return tr("Residual");
        case Status: return tr("Status");
    }
    return {};
}

Qt::ItemFlags MarkerTableModel::flags(const QModelIndex& index) const {
    Qt::ItemFlags f = QAbstractTableModel::flags(index);
    if (!index.isValid()) return f | Qt::ItemIsDropEnabled;
    f |= Qt::ItemIsDragEnabled;
    if (index.column() == Name || index.column() == SourceVertex || index.column() == TargetVertex) f |= Qt::ItemIsEditable;
    return f;
}

bool MarkerTableModel::setData(const QModelIndex& index, const QVariant& value, int role) {
    if (role != Qt::EditRole || !index.isValid()) return false;
    if (index.column() == Name) {
        commands::renameMarkerPair(*m_doc, index.row(), value.toString().trimmed().toStdString());
        return true;
    }
    bool ok = false;
    const int v = value.toInt(&ok);
    if (!ok) return false;
    const int side = index.column() == SourceVertex ? 0 : index.column() == TargetVertex ? 1 : -1;
    if (side < 0) return false;
    const LoadedCharacter* c = side == 0 ? m_doc->source() : m_doc->target();
    if (!c || v < 0 || v >= c->welded.mesh.vertexCount()) return false;
    commands::moveMarker(*m_doc, index.row(), side, v);  // the document's signal refreshes the view
    return true;
}

bool MarkerTableModel::moveRows(const QModelIndex&, int row, int count, const QModelIndex&, int destRow) {
    if (count != 1) return false;
    const int to = destRow > row ? destRow - 1 : destRow;
    commands::reorderMarkerPair(*m_doc, row, to);
    return true;
}

bool MarkerTableModel::removeRows(int row, int count, const QModelIndex&) {
    std::vector<int> rows;
    for (int r = row; r < row + count; ++r) rows.push_back(r);
    commands::removeMarkerPairs(*m_doc, rows);
    return true;
}

}  // namespace rt::ui
