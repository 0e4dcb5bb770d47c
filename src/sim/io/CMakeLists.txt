# What a flight writes: the CSV and its metadata, the summary JSON, output files replaced atomically.
bioquad_sim_room(io SOURCES csv.cpp escape.cpp output.cpp summary.cpp PUBLIC bioquad_sim_flight
                 PRIVATE nlohmann_json::nlohmann_json)
