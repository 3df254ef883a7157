list(APPEND RT_CORE_SOURCES mesh/tri_mesh.cpp mesh/character.cpp mesh/mesh_parts.cpp mesh/subdivide_character.cpp
  mesh/skinning.cpp mesh/character_transform.cpp)
