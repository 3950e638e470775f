# p(g) per goal id (eq. 2.15-2.20); probabilities sum to 1.
Header header
string[] ids
float64[] probabilities
