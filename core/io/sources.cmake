list(APPEND RT_CORE_SOURCES io/character_import.cpp io/character_export.cpp io/inspect.cpp io/gltf_writer.cpp io/collada_writer.cpp io/fbx_writer.cpp io/obj_reader.cpp io/iqm_reader.cpp io/scene_repairs.cpp io/json_file.cpp
  io/atomic_file.cpp)
