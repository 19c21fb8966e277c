//! tdroute-predictor: the paper's traffic model and its horizon rollout into snapshots.
