"""The experiment of section V: where the simulator, the vision features and the learner meet."""
