add_test(NAME cli_placeholder COMMAND true)
