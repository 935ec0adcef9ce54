"""The scripted expert, one script per subtask (see `nesycr.env.expert`)."""
