# The `ffmpc` command: one file per subcommand under apps/ffmpc/.
