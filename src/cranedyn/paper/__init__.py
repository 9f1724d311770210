"""The source paper's numerical studies (section 4) and the report that sets them beside the
paper's numbers."""
