"""The agent runtime: blackboard, scheduler, agent shell, preprocessing, carttraj."""
