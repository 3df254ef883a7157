#pragma once
// Builders the step pages (and the weight tools) share: a push button found by its object name, and rows of
// widgets that end in a stretch.
#include <QString>
#include <initializer_list>
#include <utility>

class QHBoxLayout;
class QPushButton;
class QWidget;

namespace rt::ui {

/// A push button with an object name (what the tests and the screenshot tour find it by) and, unless empty,
/// a tool tip.
QPushButton* namedButton(const QString& text, const QString& name, const QString& toolTip = {});
/// A row of `widgets`, then a stretch.
QHBoxLayout* widgetRow(std::initializer_list<QWidget*> widgets);
/// A row of label and field pairs ("seed" [spin box]), then a stretch.
QHBoxLayout* labelledRow(std::initializer_list<std::pair<QString, QWidget*>> fields);

}  // namespace rt::ui
