# rigtransfer_ui: Qt6 Widgets + VTK (VTK stays in viewports/).
set(RT_UI_SOURCES
  main_window.cpp main_window.h main_window_layout.cpp main_window_files.cpp screenshot_tour.cpp surface_of.cpp surface_of.h
  document.cpp document.h help_text.cpp help_text.h
  steps/step_page.cpp steps/step_page.h steps/page_widgets.cpp steps/page_widgets.h steps/load_page.cpp steps/load_page.h
  steps/candidates_page.cpp steps/candidates_page.h steps/markers_page.cpp steps/markers_page.h
  steps/correspondence_page.cpp steps/correspondence_page.h steps/transfer_page.cpp steps/transfer_page.h
  steps/preview_page.cpp steps/preview_page.h steps/export_page.cpp steps/export_page.h steps/timeline.cpp steps/timeline.h steps/preview_actions.cpp
  steps/symmetric_placement.cpp steps/suggested_pairs.cpp symmetric_markers.cpp symmetric_markers.h
  steps/weight_tools.cpp steps/weight_tools.h weight_edits.cpp weight_edits.h
  view_actions.cpp joint_colors.cpp joint_colors.h skinned_positions.cpp skinned_positions.h
  commands/commands.cpp commands/commands.h
  models/marker_table_model.cpp models/marker_table_model.h models/marker_colors.h
  panels/character_panel.cpp panels/character_panel.h
  workers/stage_worker.cpp workers/stage_worker.h workers/stage_launcher.cpp workers/stage_launcher.h
  workers/built_stages.cpp workers/built_stages.h workers/suggest_launcher.cpp
  viewports/vtk_viewport.cpp viewports/vtk_viewport.h viewports/vtk_scene.h viewports/gl_format.h
  viewports/vtk_surface.cpp viewports/vtk_overlays.cpp viewports/vtk_camera.cpp viewports/vtk_picking.cpp viewports/vtk_input.cpp
)
add_library(rigtransfer_ui STATIC ${RT_UI_SOURCES})
set_target_properties(rigtransfer_ui PROPERTIES AUTOMOC ON AUTORCC ON)
target_include_directories(rigtransfer_ui PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rigtransfer_ui PUBLIC rigtransfer_core Qt6::Widgets Qt6::OpenGL Qt6::OpenGLWidgets Qt6::Concurrent
                                     PRIVATE ${VTK_LIBRARIES})
vtk_module_autoinit(TARGETS rigtransfer_ui MODULES ${VTK_LIBRARIES})
rt_warnings(rigtransfer_ui)
# Stages are wired in only once their implementation is part of the core library (RT_HAVE_NAME: core/FILE.cpp).
foreach(stage CANDIDATES=markers/candidates CORRESPONDENCE=correspondence/correspondence FBX_EXPORT=io/fbx_writer
              TRANSFER=pipeline/transfer_pipeline)
  string(REPLACE "=" ";" stage ${stage})
  list(GET stage 0 name)
  list(GET stage 1 file)
  if(EXISTS ${PROJECT_SOURCE_DIR}/core/${file}.cpp)
    target_compile_definitions(rigtransfer_ui PRIVATE RT_HAVE_${name}=1)
  endif()
endforeach()
