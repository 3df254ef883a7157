#pragma once
// Which pipeline stages this build has (a stage is wired in once its core implementation exists).

namespace rt::ui {

bool candidatesBuiltIn();
bool correspondenceBuiltIn();
bool transferBuiltIn();

}  // namespace rt::ui
