list(APPEND RT_CORE_SOURCES rig/skinning.cpp)
list(APPEND RT_CORE_SOURCES rig/closest_point.cpp rig/skeleton_transfer.cpp rig/skin_transfer.cpp)
list(APPEND RT_CORE_SOURCES rig/animation_transfer.cpp rig/rig_evaluation.cpp)
list(APPEND RT_CORE_SOURCES rig/target_maker.cpp rig/joint_placement.cpp)
