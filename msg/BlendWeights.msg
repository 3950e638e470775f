# Arbitration of the hybrid blend (eq. 2.29-2.32): w_sc + w_ca = 1, alpha the intervention angle [rad].
Header header
float64 w_sc
float64 w_ca
float64 alpha
