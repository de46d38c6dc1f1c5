# Locally weighted regression model of one segment's DMP library (/lwr/model), one message per
# generalized segment. Prediction for a task parameter x_q (dmp/_lwr.py):
#   w_k = exp(-1/2 (x_k - x_q)^T D (x_k - x_q)),
#   beta = (X_b^T W X_b + regularization * diag(penalty))^-1 X_b^T W Y,  y_q = [x_q^T 1] beta
# with X_b = [task_parameters 1]. Lossless for the regression: task_parameters, values, metric,
# penalty and regularization rebuild dmp._lwr.LWR exactly (LWR.from_params).
# Matrices row-major. header.stamp = 0 (a model, not a sample); header.frame_id = the library's frame.
std_msgs/Header header
string segment                  # segment label
string group                    # DOF group of the primitives ("pose", "position", ...)
string method                   # "lwr" | "gpr" | "promp" | "nearest" | "mean" | "linear" (gpr, promp: no bandwidth)
string task                     # task parameter kinds ("object_start", "hand_end+start", "config")
string[] sources                # the library's fit logs (file names), one per demonstration
uint32 n_demos                  # n
uint32 n_task                   # d
float64[] task_parameters       # (n, d) X
string[] predicted              # predicted parameter entries ("weights", "goal", "q_goal", ...)
uint32[] predicted_columns      # number of columns of each entry in values
string goal_relative_to_task    # entry stored as (value - task position) ("" if none)
float64[] values                # (n, p) Y: what is regressed (quaternions as rotation vectors
                                # relative to the first demonstration's)
float64[] metric                # (d, d) D actually used (= base_metric / bandwidth^2)
float64[] base_metric           # (d, d) one length scale per 3-D task position
float64 bandwidth               # h, in units of the task spread (inf: global linear)
float64 regularization          # lambda of the slope ridge (dimensionless)
float64[] penalty               # (d + 1) ridge diagonal R (0 for the bias)
float64[] input_scale           # (d) spread of each task column
float64[] output_scale          # (p) spread of each value column
float64 loo_error               # leave-one-out criterion at the chosen bandwidth / ridge
string criterion                # leave-one-out criterion ("parameters", ...)
