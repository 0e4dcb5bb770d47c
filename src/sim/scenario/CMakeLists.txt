# The scenario: its model, the schema tables every consumer walks, scenario files and their validation.
include(sources.cmake)
bioquad_sim_room(scenario SOURCES ${BIOQUAD_SCENARIO_SOURCES} PUBLIC bioquad::bioquad bioquad_sim_models
                 PRIVATE ${bioquad_toml_lib})
