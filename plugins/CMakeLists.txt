# Each plugin folder builds one shared object named after the folder.
