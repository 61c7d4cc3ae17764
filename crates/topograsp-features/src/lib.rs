//! Topographic features (HAF, SHAF, CF, DICF, BCF): definitions, files, fast extraction, HAF generation
