// placeholder, replaced as the deliver stage lands
