"""Visual robot homing with Sarsa(lambda), JDM and RBF features."""
