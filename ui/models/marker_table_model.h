#pragma once
#include <QAbstractTableModel>

namespace rt::ui {
class Document;

/// Marker pairs as a table: pair number, name, source vertex, target vertex, residual, status.
/// Name and vertex cells are editable; edits and drag-reordering go through the undo stack.
class MarkerTableModel : public QAbstractTableModel {
    Q_OBJECT
public:
    enum Column { Number, Name, SourceVertex, TargetVertex, Residual, Status, ColumnCount };
    explicit MarkerTableModel(Document* doc, QObject* parent = nullptr);

    int rowCount(const QModelIndex& parent = {}) const override;
    int columnCount(const QModelIndex& parent = {}) const override;
    QVariant data(const QModelIndex& index, int role) const override;
    QVariant headerData(int section, Qt::Orientation o, int role) const override;
    Qt::ItemFlags flags(const QModelIndex& index) const override;
    bool setData(const QModelIndex& index, const QVariant& value, int role) override;
    bool moveRows(const QModelIndex& src, int row, int count, const QModelIndex& dst, int destRow) override;
    bool removeRows(int row, int count, const QModelIndex& parent = {}) override;

private:
    Document* m_doc;
    int m_rows = 0;  ///< rows the view knows of
};

}  // namespace rt::ui
