//! Command-line interface of `tdroute-router`: one file per subcommand.
