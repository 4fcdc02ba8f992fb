// placeholder, replaced as the read stage lands
