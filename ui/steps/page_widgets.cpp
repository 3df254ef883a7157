#include "ui/steps/page_widgets.h"

#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>

namespace rt::ui {

QPushButton* namedButton(const QString& text, const QString& name, const QString& toolTip) {
    auto* b = new QPushButton(text);
    b->setObjectName(name);
    if (!toolTip.isEmpty()) b->setToolTip(toolTip);
    return b;
}

QHBoxLayout* widgetRow(std::initializer_list<QWidget*> widgets) {
    auto* row = new QHBoxLayout;
    for (QWidget* w : widgets) row->addWidget(w);
    row->addStretch(1);
    return row;
}

QHBoxLayout* labelledRow(std::initializer_list<std::pair<QString, QWidget*>> fields) {
    auto* row = new QHBoxLayout;
    for (const auto& [label, field] : fields) {
        row->addWidget(new QLabel(label));
        row->addWidget(field);
    }
    row->addStretch(1);
    return row;
}

}  // namespace rt::ui
