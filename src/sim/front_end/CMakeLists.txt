# What bioquad_sim, bioquad_campaign and the Python module share: --set overrides and their error mapping,
# scenario resolution, outputs and exit statuses.
bioquad_sim_room(front_end SOURCES front_end.cpp overrides.cpp PUBLIC bioquad_sim_campaign)
