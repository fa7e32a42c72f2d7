rov_glob_library(rov_host_sim DIRS . LINK rov_control rov_hal rov_drivers)
rov_use_pch(rov_host_sim lib)
