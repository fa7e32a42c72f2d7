# Pure math: no I/O, no OS calls, no hal/. Every .cpp below this folder is part of rov_control.
rov_glob_library(rov_control DIRS .)
rov_use_pch(rov_control)
