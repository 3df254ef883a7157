list(APPEND RT_CORE_SOURCES rig/skinning.cpp)
