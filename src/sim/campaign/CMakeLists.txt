# Campaigns: randomized flights across threads and shards, campaign files, rows files.
bioquad_sim_room(campaign SOURCES campaign.cpp campaign_file.cpp rows_file.cpp PUBLIC bioquad_sim_io
                 PRIVATE ${bioquad_toml_lib} Threads::Threads)
