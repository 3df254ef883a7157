// MainWindow's suggested marker pairs (issue 18): step 3's "Suggest pairs" and accepting them. In a file
// of its own so that main_window.cpp does not grow.
#include <QItemSelectionModel>
#include <QTableView>

#include "ui/commands/commands.h"
#include "ui/document.h"
#include "ui/main_window.h"
#include "ui/workers/stage_launcher.h"

namespace rt::ui {

bool MainWindow::suggestPairs() { return m_launcher->suggestPairs(); }

int MainWindow::acceptSuggestedPairs(bool all) {
    std::vector<int> rows;
    if (all) {
        rows = commands::suggestedRows(*m_doc);
    } else {
        for (const auto& i : m_markerTable->selectionModel()->selectedRows()) rows.push_back(i.row());
        if (rows.empty() && m_doc->selectedPair() >= 0) rows.push_back(m_doc->selectedPair());
    }
    const int accepted = commands::acceptMarkerPairs(*m_doc, rows);
    if (accepted > 0) log(tr("accepted %1 suggested pair%2").arg(accepted).arg(accepted == 1 ? "" : "s"));
    return accepted;
}

}  // namespace rt::ui
