# One probabilistic movement primitive (Paraschos et al. 2013): one segment and one group of
# degrees of freedom, learned from several demonstrations (/promp/model, one message per primitive).
# y(z) = Psi(z)^T w, w ~ N(weight_mean, weight_cov), z = (t - t_0) / duration in [0, 1]; Psi: n_basis
# normalized Gaussians per dimension, centers linspace(0, 1), h = -1 / (8 n_basis^2 ln(overlap))
# (dmp/_promp_basis.py); weights dimension-major. A pose ("cartesian_promp") is a 6-D ProMP over
# [x, y, z, r_x, r_y, r_z], r = log(q_ref^-1 q) the rotation vector in the tangent space at q_ref.
# Lossless: every field of get_params() (dmp/_promp_params.py), so pipeline/codecs/promp.py rebuilds
# the model exactly. Units SI (m, rad, s); quaternions (x, y, z, w); matrices row-major.
# header.stamp = recording start + segment start; header.frame_id = the demonstrations' frame.
std_msgs/Header header
string name                      # segment label
uint32 index                     # position of the segment in execution order
string group                     # DOF group: "pose" | "position" | "aperture" | "joints"
string kind                      # "promp" | "cartesian_promp"
string method                    # "least_squares" | "em"
string[] dof_names               # names of the n_dims dimensions
uint32 n_dims
uint32 n_basis
float64 overlap
float64 regularization           # ridge of the per-demonstration least squares
float64 covariance_regularization
uint32 n_iter                    # EM: iteration limit
float64 min_delta                # EM: stopping threshold
uint32 iterations                # EM iterations run (0: least squares)
float64 noise_variance
float64 duration                 # mean demonstration duration (s)
float64 segment_start            # s from the recording start
uint32 n_demos
float64[] durations              # (n_demos) each demonstration's duration (s)
float64[] weight_mean            # (n_dims n_basis)
float64[] weight_cov             # (n_dims n_basis, n_dims n_basis)
float64[] weights                # (n_demos, n_dims n_basis) per-demonstration weights
float64[] q_ref                  # (4) tangent-space reference of a pose; empty otherwise
string[] sources                 # the demonstrations' names
