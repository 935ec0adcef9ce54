"""The paper's VLM baselines (supplementary B.5): other ways from a demonstration to a task specification.

Each asks the VLM the questions of its own paper, adapted to the cross-domain setting as
supplementary B.5 describes, and hands the action plan it ends with to the shared code
writer. None of them runs offline: their stages are free-form questions only a model answers.
"""
