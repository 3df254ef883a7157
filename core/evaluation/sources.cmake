list(APPEND RT_CORE_SOURCES evaluation/rig_evaluation.cpp evaluation/target_maker.cpp)
