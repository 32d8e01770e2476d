"""Design a motor from its specification (§7.2, Fig.7.1): spec file, sizing milestones,
mechanical helpers (§3.1.1.2), actuator catalogue, automated search and report.

``spec`` reads the specification; ``milestones`` holds the pre-sizing rules and the consistency
check; ``mechanics`` the hinge, spring and dovetail helpers; ``catalogue`` the actuators;
``search`` the NSGA-II search through the sweep engine; ``report`` the output folder.
"""
