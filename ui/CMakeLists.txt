# rigtransfer_ui: Qt6 Widgets + VTK (VTK stays in viewports/).
set(RT_UI_SOURCES
  main_window.cpp main_window.h
)
add_library(rigtransfer_ui STATIC ${RT_UI_SOURCES})
set_target_properties(rigtransfer_ui PROPERTIES AUTOMOC ON AUTORCC ON)
target_include_directories(rigtransfer_ui PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rigtransfer_ui PUBLIC rigtransfer_core Qt6::Widgets Qt6::OpenGL Qt6::OpenGLWidgets Qt6::Concurrent
                                     PRIVATE ${VTK_LIBRARIES})
vtk_module_autoinit(TARGETS rigtransfer_ui MODULES ${VTK_LIBRARIES})
rt_warnings(rigtransfer_ui)
